#include "crust/util/progress.hpp"

namespace crust {

void Progress::begin(const std::string& stage) {
  std::lock_guard lock(mutex_);
  stage_ = stage;
  start_ = std::chrono::steady_clock::now();
  done_ = 0;
  total_ = 0;
}

void Progress::set_total(std::uint64_t total) { total_ = total; }

void Progress::end() {
  std::lock_guard lock(mutex_);
  stage_.clear();
}

Progress::Snapshot Progress::snapshot() const {
  std::lock_guard lock(mutex_);
  Snapshot s;
  s.stage = stage_;
  s.done = done_.load(std::memory_order_relaxed);
  s.total = total_.load(std::memory_order_relaxed);
  s.seconds = stage_.empty() ? 0 : std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  return s;
}

}  // namespace crust
