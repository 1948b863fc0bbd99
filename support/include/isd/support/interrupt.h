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

/// Whether the host that owns SIGINT (the Python module, see SigintToStop) asked the running work to
/// end now. Long loops (a simulation's steps, a list of tasks, a compile) poll it, since in such a
/// host no watcher ends the process. Never true in the command-line program.
bool abandon_requested() noexcept;
/// Throws Interrupted when abandon_requested().
void throw_if_abandoned();

/// For a host that owns SIGINT (the Python module, which releases the GIL for a long call): while
/// any such scope is alive, SIGINT only sets the stop flag and abandon_requested() — no watcher
/// ends the process — and the host's own handler is back once the last scope ends (the flags are
/// then cleared). interrupted() says whether a SIGINT came while this scope was alive: the host then
/// raises its own exception (KeyboardInterrupt). Thread-safe; scopes may nest and overlap.
class SigintToStop {
 public:
  SigintToStop();
  ~SigintToStop();
  SigintToStop(const SigintToStop&) = delete;
  SigintToStop& operator=(const SigintToStop&) = delete;
  bool interrupted() const noexcept;

 private:
  unsigned long first_;
};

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
