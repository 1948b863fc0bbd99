// isd/support/interrupt.h — the process-wide stop flag and what SIGINT / SIGTERM do.
//
// install_interrupt_handlers() makes the first signal set the stop flag. Inside a StopScope (code
// that polls stop_requested() between its steps: the GA's generations, Ceres iterations, the
// report's steps) that is all: the code stops at its next check, keeps the previous output and the
// program exits with kInterruptedExit. Outside a StopScope, or when the scope's grace period
// passes, or at a second signal, a watcher thread removes every registered temporary (files.h)
// and ends the process at once with kInterruptedExit.
#pragma once

#include <chrono>
#include <stdexcept>

namespace isd::support {

/// Exit status after an interruption (128 + SIGINT, as shells report it).
inline constexpr int kInterruptedExit = 130;

/// Ask running work to stop at its next check. Async-signal-safe (lock-free atomic store).
void request_stop() noexcept;
void clear_stop() noexcept;
bool stop_requested() noexcept;
/// Whether SIGINT or SIGTERM came since install_interrupt_handlers(). Unlike the stop flag it is
/// never cleared (an optimiser clears the flag when it starts; a later step must still stop).
bool interrupt_received() noexcept;

/// Thrown by code that noticed stop_requested() and unwound (temporaries are removed on the way).
class Interrupted : public std::runtime_error {
 public:
  Interrupted() : std::runtime_error("interrupted") {}
};
/// Throws Interrupted when a stop was requested.
void throw_if_stopped();

/// Installs the SIGINT and SIGTERM handlers and the watcher thread (once; later calls do nothing).
void install_interrupt_handlers();

/// While alive, the first signal only sets the stop flag; if the work has not finished `grace`
/// later, the watcher ends the process as outside a scope. Scopes nest (the innermost grace wins).
class StopScope {
 public:
  explicit StopScope(std::chrono::milliseconds grace = std::chrono::milliseconds::max());
  ~StopScope();
  StopScope(const StopScope&) = delete;
  StopScope& operator=(const StopScope&) = delete;

 private:
  long long previous_ms_;
};

}  // namespace isd::support
