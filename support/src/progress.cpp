// Progress scopes and the throttle of progress lines (isd/support/progress.h).
#include "isd/support/progress.h"

#include <utility>

namespace isd::support {
namespace {
thread_local ProgressScope* g_scope = nullptr;
}

ProgressScope::ProgressScope(std::function<void(double)> sink) : sink_(std::move(sink)), previous_(g_scope) {
  g_scope = this;
}

ProgressScope::~ProgressScope() { g_scope = previous_; }

void report_progress(std::uint64_t done, std::uint64_t total) noexcept {
  ProgressScope* scope = g_scope;
  if (scope == nullptr || !scope->sink_ || total == 0) return;
  try {
    scope->sink_(done >= total ? 1.0 : static_cast<double>(done) / static_cast<double>(total));
  } catch (...) {
    // A line that cannot be printed is no reason to stop a simulation.
  }
}

ProgressThrottle::ProgressThrottle(std::chrono::milliseconds quiet, std::chrono::milliseconds interval)
    : start_(Clock::now()), quiet_(quiet), interval_(interval) {}

bool ProgressThrottle::due(bool final) {
  const Clock::time_point now = Clock::now();
  if (final) return printed_;
  if (now - start_ < quiet_ || (printed_ && now - last_ < interval_)) return false;
  last_ = now;
  printed_ = true;
  return true;
}

double ProgressThrottle::seconds() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

}  // namespace isd::support
