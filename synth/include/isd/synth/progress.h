// isd/synth/progress.h — how a long derivation or compile says so up front, and then how far it is,
// so that it is never minutes of silence (docs/derivation.md, "Long derivations").
#pragma once

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace isd::synth {

/// Receives one line per notice (without a trailing newline or an "isd: " prefix).
using ProgressSink = std::function<void(const std::string& line)>;

/// Replaces where notices go; an empty function silences them. The default writes "isd: LINE" to
/// standard error. Set it before deriving, not while a derivation runs in another thread.
void set_progress_sink(ProgressSink sink);

namespace detail {

/// Passes `line` to the sink.
void notify(const std::string& line);

/// While alive, notifies "still ACTIVITY (STEP, N s so far)" every `period` (e.g. ACTIVITY "deriving
/// 'chain8'"); step() names what runs now, and without one the notice is "still ACTIVITY (N s so
/// far)". The first notice comes one period after construction.
class Heartbeat {
 public:
  Heartbeat(std::string activity, std::chrono::milliseconds period);
  ~Heartbeat();
  Heartbeat(const Heartbeat&) = delete;
  Heartbeat& operator=(const Heartbeat&) = delete;
  void step(const std::string& what);

 private:
  void run();
  std::string activity_, step_;
  std::chrono::milliseconds period_;
  std::chrono::steady_clock::time_point start_;
  std::mutex m_;
  std::condition_variable cv_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace detail
}  // namespace isd::synth
