// Memory figures from /proc/self/status.
#include "crust/util/memory.hpp"

#include <malloc.h>

#include <array>
#include <cctype>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <utility>

#include <unistd.h>

namespace crust {
namespace {

std::uint64_t status_kib(const char* field) {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  if (!f) return 0;
  char line[256];
  std::uint64_t value = 0;
  const std::size_t len = std::strlen(field);
  while (std::fgets(line, sizeof line, f)) {
    if (std::strncmp(line, field, len) == 0 && line[len] == ':') {
      value = std::strtoull(line + len + 1, nullptr, 10);
      break;
    }
  }
  std::fclose(f);
  return value * 1024;
}

}  // namespace

void reset_peak_rss() {
  if (std::FILE* f = std::fopen("/proc/self/clear_refs", "w")) {
    std::fputs("5", f);
    std::fclose(f);
  }
}

std::uint64_t peak_rss_bytes() { return status_kib("VmHWM"); }
std::uint64_t current_rss_bytes() { return status_kib("VmRSS"); }
std::uint64_t current_private_bytes() { return status_kib("RssAnon"); }

void release_free_memory() {
#if defined(__GLIBC__)
  ::malloc_trim(0);
#endif
}

std::uint64_t physical_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page = ::sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page)
                               : std::uint64_t{4} << 30;
}

std::uint64_t resolve_memory_budget(std::uint64_t configured) {
  return configured > 0 ? configured : physical_memory_bytes() / 2;
}

std::optional<std::uint64_t> parse_byte_size(std::string_view text) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.front()))) text.remove_prefix(1);
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.remove_suffix(1);
  double value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || !(value >= 0)) return std::nullopt;
  std::string unit(end, text.data() + text.size());
  while (!unit.empty() && unit.front() == ' ') unit.erase(0, 1);
  for (char& c : unit) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  static const std::array<std::pair<const char*, double>, 17> kUnits{{
      {"", 1.0}, {"b", 1.0},
      {"k", 0x1p10}, {"kib", 0x1p10}, {"kb", 1e3},
      {"m", 0x1p20}, {"mib", 0x1p20}, {"mb", 1e6},
      {"g", 0x1p30}, {"gib", 0x1p30}, {"gb", 1e9},
      {"t", 0x1p40}, {"tib", 0x1p40}, {"tb", 1e12},
      {"ki", 0x1p10}, {"mi", 0x1p20}, {"gi", 0x1p30},
  }};
  for (const auto& [name, scale] : kUnits) {
    if (unit == name) {
      const double bytes = std::round(value * scale);
      if (bytes > 0x1p63) return std::nullopt;
      return static_cast<std::uint64_t>(bytes);
    }
  }
  return std::nullopt;
}

std::string format_byte_size(std::uint64_t bytes) {
  static const std::array<const char*, 5> kNames{"B", "KiB", "MiB", "GiB", "TiB"};
  double v = static_cast<double>(bytes);
  std::size_t u = 0;
  while (u + 1 < kNames.size() && v >= 1024 && std::fmod(v, 1024) == 0) {
    v /= 1024;
    ++u;
  }
  if (v >= 10240 && u + 1 < kNames.size()) {  // not a round multiple: one decimal is enough
    while (u + 1 < kNames.size() && v >= 1024) {
      v /= 1024;
      ++u;
    }
    char text[32];
    std::snprintf(text, sizeof text, "%.1f%s", v, kNames[u]);
    return text;
  }
  char text[32];
  std::snprintf(text, sizeof text, "%.0f%s", v, kNames[u]);
  return text;
}

PrivateMemorySampler::PrivateMemorySampler(int interval_ms, std::chrono::steady_clock::time_point start)
    : start_(start) {
  peak_ = current_private_bytes();
  sample();
  thread_ = std::thread([this, interval_ms] {
    while (!stop_.load()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(interval_ms));
      sample();
    }
  });
}

void PrivateMemorySampler::sample() {
  const std::uint64_t now = current_private_bytes();
  if (now > peak_.load()) peak_ = now;
  if (seen_++ % stride_ != 0) return;
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const std::uint64_t rss = current_rss_bytes();
  const std::lock_guard lock(series_mutex_);
  series_.seconds.push_back(t);
  series_.private_bytes.push_back(now);
  series_.rss_bytes.push_back(rss);
  if (series_.seconds.size() < kMaxRows) return;
  const auto thin = [](auto& v) {
    for (std::size_t i = 0; 2 * i < v.size(); ++i) v[i] = v[2 * i];
    v.resize((v.size() + 1) / 2);
  };
  thin(series_.seconds);
  thin(series_.private_bytes);
  thin(series_.rss_bytes);
  stride_ *= 2;
}

PrivateMemorySampler::~PrivateMemorySampler() {
  stop_ = true;
  thread_.join();
}

std::uint64_t PrivateMemorySampler::peak() const {
  const std::uint64_t now = current_private_bytes();
  return now > peak_.load() ? now : peak_.load();
}

MemorySeries PrivateMemorySampler::series() const {
  const std::lock_guard lock(series_mutex_);
  return series_;
}

}  // namespace crust
