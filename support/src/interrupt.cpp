// The stop flag, the SIGINT/SIGTERM handlers and the watcher thread that ends the process.
#include "isd/support/interrupt.h"

#include "isd/support/files.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <limits>
#include <mutex>
#include <thread>

namespace isd::support {
namespace {

std::atomic<bool> g_stop{false};
std::atomic<int> g_signals{0};
// Grace of the innermost StopScope in milliseconds; -1 outside every scope. The handler copies it
// at the signal, so that the watcher decides by the scope the signal came in, not a later one.
std::atomic<long long> g_grace_ms{-1};
std::atomic<long long> g_grace_at_signal{-1};
int g_pipe[2] = {-1, -1};
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<int>::is_always_lock_free &&
                  std::atomic<long long>::is_always_lock_free,
              "the signal handler may only touch lock-free atomics");

extern "C" void on_signal(int) {
  const int saved = errno;
  g_stop.store(true, std::memory_order_relaxed);
  g_grace_at_signal.store(g_grace_ms.load());
  g_signals.fetch_add(1, std::memory_order_relaxed);
  const char byte = 1;
  (void)!::write(g_pipe[1], &byte, 1);  // wakes the watcher (async-signal-safe)
  errno = saved;
}

[[noreturn]] void end_now() {
  remove_registered_temporaries();
  static const char msg[] = "isd: interrupted\n";
  (void)!::write(2, msg, sizeof msg - 1);
  ::_exit(kInterruptedExit);
}

// Waits for a byte on the pipe for at most `ms` (-1: forever); true when one came.
bool wait_signal(long long ms) {
  pollfd p{g_pipe[0], POLLIN, 0};
  const int timeout = ms < 0 || ms > std::numeric_limits<int>::max() ? -1 : static_cast<int>(ms);
  for (;;) {
    const int rc = ::poll(&p, 1, timeout);
    if (rc < 0 && errno == EINTR) continue;
    if (rc <= 0) return false;
    char buf[64];
    (void)!::read(g_pipe[0], buf, sizeof buf);
    return true;
  }
}

void watch() {
  for (;;) {
    if (!wait_signal(-1)) continue;
    if (g_signals.load() >= 2) end_now();
    const long long grace = g_grace_at_signal.load();
    if (grace < 0) end_now();                                      // nothing polls the flag: stop here
    if (grace == std::numeric_limits<long long>::max()) continue;  // the work stops itself
    // The work polls the flag; give it `grace` to stop, then end it. A second signal ends it now.
    (void)wait_signal(grace);
    end_now();
  }
}

// SigintToStop: the SIGINTs seen while a scope was alive, and whether work must end now.
std::atomic<unsigned long> g_bridged{0};
std::atomic<bool> g_abandon{false};
static_assert(std::atomic<unsigned long>::is_always_lock_free, "the signal handler may only touch lock-free atomics");
std::mutex g_bridge_mutex;
int g_bridge_scopes = 0;
struct sigaction g_host_action {};

extern "C" void on_bridged_sigint(int) {
  g_stop.store(true, std::memory_order_relaxed);
  g_abandon.store(true, std::memory_order_relaxed);
  g_bridged.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace

bool abandon_requested() noexcept { return g_abandon.load(std::memory_order_relaxed); }

void throw_if_abandoned() {
  if (abandon_requested()) throw Interrupted();
}

SigintToStop::SigintToStop() {
  std::lock_guard<std::mutex> lock(g_bridge_mutex);
  if (g_bridge_scopes++ == 0) {
    struct sigaction sa {};
    sa.sa_handler = on_bridged_sigint;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    ::sigaction(SIGINT, &sa, &g_host_action);
  }
  first_ = g_bridged.load();
}

SigintToStop::~SigintToStop() {
  std::lock_guard<std::mutex> lock(g_bridge_mutex);
  if (--g_bridge_scopes == 0) {
    ::sigaction(SIGINT, &g_host_action, nullptr);
    if (g_abandon.exchange(false)) g_stop.store(false);
  }
}

bool SigintToStop::interrupted() const noexcept { return g_bridged.load() != first_; }

void request_stop() noexcept { g_stop.store(true, std::memory_order_relaxed); }
void clear_stop() noexcept { g_stop.store(false, std::memory_order_relaxed); }
bool stop_requested() noexcept { return g_stop.load(std::memory_order_relaxed); }
bool interrupt_received() noexcept { return g_signals.load(std::memory_order_relaxed) > 0; }

void throw_if_stopped() {
  if (stop_requested()) throw Interrupted();
}

void install_interrupt_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (::pipe2(g_pipe, O_CLOEXEC | O_NONBLOCK) != 0) return;  // without a pipe: default dispositions
    std::thread(watch).detach();
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    ::sigaction(SIGINT, &sa, nullptr);
    ::sigaction(SIGTERM, &sa, nullptr);
  });
}

StopScope::StopScope(std::chrono::milliseconds grace)
    : previous_ms_(g_grace_ms.exchange(grace == std::chrono::milliseconds::max()
                                           ? std::numeric_limits<long long>::max()
                                           : static_cast<long long>(grace.count()))) {}

StopScope::~StopScope() { g_grace_ms.store(previous_ms_); }

}  // namespace isd::support
