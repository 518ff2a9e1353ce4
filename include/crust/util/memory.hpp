// Process memory, from /proc/self/status: peak resident set (VmHWM) and private
// (anonymous) memory, whose peak a background sampler tracks.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

namespace crust {

std::uint64_t peak_rss_bytes();       // VmHWM
/// Starts peak_rss_bytes over from the current resident size (Linux: /proc/self/clear_refs
/// "5"), so that each input of a job has its own peak; nothing where that is not supported.
void reset_peak_rss();
std::uint64_t current_rss_bytes();    // VmRSS
std::uint64_t current_private_bytes();  // RssAnon

/// Hands the heap's free memory back to the system (glibc's malloc_trim): memory freed by a
/// stage's many medium-sized blocks stays in malloc's arenas, counted as private memory,
/// until then (measured: 10M points, 620 MiB after the decimation, 120 MiB after the trim).
void release_free_memory();

std::uint64_t physical_memory_bytes();  // total RAM (sysconf)

/// The memory budget in bytes: `configured`, or half of the physical memory when 0.
std::uint64_t resolve_memory_budget(std::uint64_t configured);

/// "2GiB", "512 MiB", "1.5GB", "800M", "1048576" (bytes); binary units KiB/MiB/GiB/TiB and
/// K/M/G/T, decimal kB/MB/GB/TB. nullopt when `text` is none of these.
std::optional<std::uint64_t> parse_byte_size(std::string_view text);
/// `bytes` in the largest binary unit that keeps it readable ("2GiB", "1.5GiB", "300MiB").
std::string format_byte_size(std::uint64_t bytes);

/// Memory over a run: one row per sample, seconds since the run's start.
struct MemorySeries {
  std::vector<double> seconds;
  std::vector<std::uint64_t> private_bytes;  // RssAnon
  std::vector<std::uint64_t> rss_bytes;      // VmRSS
};

/// Samples RssAnon every few milliseconds while alive; peak() is the largest value seen.
/// Also keeps the series of RssAnon and VmRSS (series()), thinned to every other row each
/// time it reaches kMaxRows, so that a night-long run keeps at most kMaxRows rows.
class PrivateMemorySampler {
 public:
  static constexpr std::size_t kMaxRows = 2048;
  explicit PrivateMemorySampler(int interval_ms = 20,
                                std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now());
  ~PrivateMemorySampler();
  PrivateMemorySampler(const PrivateMemorySampler&) = delete;
  PrivateMemorySampler& operator=(const PrivateMemorySampler&) = delete;
  std::uint64_t peak() const;
  MemorySeries series() const;

 private:
  void sample();
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> peak_{0};
  std::chrono::steady_clock::time_point start_;
  mutable std::mutex series_mutex_;
  MemorySeries series_;
  std::size_t stride_ = 1;  // keep every stride_-th sample (doubles at each thinning)
  std::size_t seen_ = 0;
  std::thread thread_;
};

}  // namespace crust
