// Progress of the running stage, for the command line to render (a live bar on a terminal,
// a line every few seconds in a log). Library code only counts; it never prints. The caller
// owns it: algorithms that count their work take a `Progress*` (nullptr: nobody watches),
// the pipeline's stage timer begins and ends the stages on the report's `progress`.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace crust {

class Progress {
 public:
  struct Snapshot {
    std::string stage;       // empty between stages
    std::uint64_t done = 0;
    std::uint64_t total = 0;  // 0 = unknown
    double seconds = 0;       // since the stage began
  };

  void begin(const std::string& stage);
  void set_total(std::uint64_t total);
  void advance(std::uint64_t n = 1) { done_.fetch_add(n, std::memory_order_relaxed); }
  void end();
  Snapshot snapshot() const;

 private:
  mutable std::mutex mutex_;
  std::string stage_;
  std::chrono::steady_clock::time_point start_;
  std::atomic<std::uint64_t> done_{0};
  std::atomic<std::uint64_t> total_{0};
};

}  // namespace crust
