// Process memory, from /proc/self/status: peak resident set (VmHWM) and private
// (anonymous) memory, whose peak a background sampler tracks.
#pragma once

#include <atomic>
#include <cstdint>
#include <thread>

namespace crust {

std::uint64_t peak_rss_bytes();       // VmHWM
std::uint64_t current_rss_bytes();    // VmRSS
std::uint64_t current_private_bytes();  // RssAnon

/// Samples RssAnon every few milliseconds while alive; peak() is the largest value seen.
class PrivateMemorySampler {
 public:
  explicit PrivateMemorySampler(int interval_ms = 20);
  ~PrivateMemorySampler();
  PrivateMemorySampler(const PrivateMemorySampler&) = delete;
  PrivateMemorySampler& operator=(const PrivateMemorySampler&) = delete;
  std::uint64_t peak() const;

 private:
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> peak_{0};
  std::thread thread_;
};

}  // namespace crust
