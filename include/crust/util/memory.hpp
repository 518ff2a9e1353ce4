// Process memory, from /proc/self/status: peak resident set (VmHWM) and private
// (anonymous) memory, whose peak a background sampler tracks.
#pragma once

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <thread>

namespace crust {

std::uint64_t peak_rss_bytes();       // VmHWM
std::uint64_t current_rss_bytes();    // VmRSS
std::uint64_t current_private_bytes();  // RssAnon

std::uint64_t physical_memory_bytes();  // total RAM (sysconf)

/// The memory budget in bytes: `configured`, or half of the physical memory when 0.
std::uint64_t resolve_memory_budget(std::uint64_t configured);

/// "2GiB", "512 MiB", "1.5GB", "800M", "1048576" (bytes); binary units KiB/MiB/GiB/TiB and
/// K/M/G/T, decimal kB/MB/GB/TB. nullopt when `text` is none of these.
std::optional<std::uint64_t> parse_byte_size(std::string_view text);
/// `bytes` in the largest binary unit that keeps it readable ("2GiB", "1.5GiB", "300MiB").
std::string format_byte_size(std::uint64_t bytes);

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
