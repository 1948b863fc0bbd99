// synth/src/progress.cpp — notices of long derivations (isd/synth/progress.h).
#include "isd/synth/progress.h"

#include <iostream>
#include <utility>

namespace isd::synth {
namespace {

std::mutex& sink_mutex() {
  static std::mutex m;
  return m;
}

ProgressSink& sink() {
  static ProgressSink s = [](const std::string& line) { std::cerr << "isd: " << line << std::endl; };
  return s;
}

}  // namespace

void set_progress_sink(ProgressSink s) {
  const std::lock_guard<std::mutex> lock(sink_mutex());
  sink() = std::move(s);
}

namespace detail {

void notify(const std::string& line) {
  const std::lock_guard<std::mutex> lock(sink_mutex());
  if (sink()) sink()(line);
}

Heartbeat::Heartbeat(std::string activity, std::chrono::milliseconds period)
    : activity_(std::move(activity)), period_(period), start_(std::chrono::steady_clock::now()) {
  thread_ = std::thread([this] { run(); });
}

Heartbeat::~Heartbeat() {
  {
    const std::lock_guard<std::mutex> lock(m_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void Heartbeat::step(const std::string& what) {
  const std::lock_guard<std::mutex> lock(m_);
  step_ = what;
}

void Heartbeat::run() {
  std::unique_lock<std::mutex> lock(m_);
  while (!cv_.wait_for(lock, period_, [this] { return stop_; })) {
    const auto s = std::chrono::duration_cast<std::chrono::seconds>(std::chrono::steady_clock::now() - start_);
    const std::string line =
        "still " + activity_ + " (" + (step_.empty() ? "" : step_ + ", ") + std::to_string(s.count()) + " s so far)";
    lock.unlock();
    notify(line);
    lock.lock();
  }
}

}  // namespace detail
}  // namespace isd::synth
