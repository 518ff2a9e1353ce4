// Memory figures from /proc/self/status.
#include "crust/memory.hpp"

#include <chrono>
#include <cstdio>
#include <cstring>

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

std::uint64_t peak_rss_bytes() { return status_kib("VmHWM"); }
std::uint64_t current_rss_bytes() { return status_kib("VmRSS"); }
std::uint64_t current_private_bytes() { return status_kib("RssAnon"); }

PrivateMemorySampler::PrivateMemorySampler(int interval_ms) {
  peak_ = current_private_bytes();
  thread_ = std::thread([this, interval_ms] {
    while (!stop_.load()) {
      const std::uint64_t now = current_private_bytes();
      if (now > peak_.load()) peak_ = now;
      std::this_thread::sleep_for(std::chrono::milliseconds(interval_ms));
    }
  });
}

PrivateMemorySampler::~PrivateMemorySampler() {
  stop_ = true;
  thread_.join();
}

std::uint64_t PrivateMemorySampler::peak() const {
  const std::uint64_t now = current_private_bytes();
  return now > peak_.load() ? now : peak_.load();
}

}  // namespace crust
