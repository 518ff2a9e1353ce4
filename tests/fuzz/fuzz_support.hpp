// libFuzzer targets (built with -DCRUST_FUZZ=ON by clang, run by tools/fuzz): each feeds the
// fuzzer's bytes to one reader. A crust::Error is the expected answer to a malformed file;
// anything else (another exception, a crash, a sanitizer report, an allocation beyond
// libFuzzer's -malloc_limit_mb) is a finding.
#pragma once

#include <spdlog/sinks/null_sink.h>
#include <spdlog/spdlog.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string_view>
#include <vector>

#include "crust/util/error.hpp"
#include "io/readers.hpp"

namespace crust::fuzz {

inline std::string_view bytes(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// The readers' warnings are formatted as in a run (their code is fuzzed too) and dropped:
/// printed, they were most of a campaign's time and a 500 MB log.
inline void quiet_log() {
  static const bool once = [] {
    auto logger = std::make_shared<spdlog::logger>("fuzz", std::make_shared<spdlog::sinks::null_sink_mt>());
    logger->set_level(spdlog::level::info);
    spdlog::set_default_logger(logger);
    return true;
  }();
  (void)once;
}

/// Runs `read`, swallowing the errors a reader is meant to give.
template <class F>
void expect_clean(F&& read) {
  quiet_log();
  try {
    read();
  } catch (const Error&) {
  }
}

/// A mesh reader's target: vertices into a collecting sink, the triangles into a vector.
template <class Reader>
int mesh_reader(Reader read, const char* file, const std::uint8_t* data, std::size_t size) {
  expect_clean([&] {
    io::PointSink sink;
    std::vector<Triangle> faces;
    read(file, bytes(data, size), sink, &faces);
  });
  return 0;
}

}  // namespace crust::fuzz
