// isd/support/progress.h — how long work says how far it is, without the work knowing who listens.
//
// A long loop calls report_progress(done, total) now and then (where it already polls the stop
// flag). Nothing happens unless the calling thread runs inside a ProgressScope, which forwards the
// fraction done to its sink; the command-line program installs one that prints a throttled line on
// stderr (ProgressThrottle), a library caller installs none and pays one thread-local read.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>

namespace isd::support {

/// While alive, report_progress() on this thread calls `sink` with the fraction done in [0, 1].
/// Scopes nest: the innermost one receives the reports; the previous one is back at its end.
class ProgressScope {
 public:
  explicit ProgressScope(std::function<void(double fraction)> sink);
  ~ProgressScope();
  ProgressScope(const ProgressScope&) = delete;
  ProgressScope& operator=(const ProgressScope&) = delete;

 private:
  std::function<void(double)> sink_;
  ProgressScope* previous_;
  friend void report_progress(std::uint64_t, std::uint64_t) noexcept;
};

/// `done` of `total` units of this thread's current work are finished. Cheap when no scope is
/// installed; a sink that throws is ignored (progress never ends a run).
void report_progress(std::uint64_t done, std::uint64_t total) noexcept;

/// When a progress line is due: never in the first `quiet` of a run (a short run prints nothing),
/// then at most once every `interval`. due(true) — the run's end — is true only when an earlier
/// line was printed, so that a run that said how far it was also says that it finished.
class ProgressThrottle {
 public:
  using Clock = std::chrono::steady_clock;
  explicit ProgressThrottle(std::chrono::milliseconds quiet = std::chrono::milliseconds(2000),
                            std::chrono::milliseconds interval = std::chrono::milliseconds(1000));
  bool due(bool final = false);
  /// Whether due() has returned true before.
  bool printed() const { return printed_; }
  double seconds() const;  ///< since construction

 private:
  Clock::time_point start_, last_{};
  std::chrono::milliseconds quiet_, interval_;
  bool printed_ = false;
};

}  // namespace isd::support
