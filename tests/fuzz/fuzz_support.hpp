// libFuzzer targets (built with -DCRUST_FUZZ=ON by clang, run by tools/fuzz): each feeds the
// fuzzer's bytes to one reader. A crust::Error is the expected answer to a malformed file;
// anything else (another exception, a crash, a sanitizer report, an allocation beyond
// libFuzzer's -malloc_limit_mb) is a finding.
#pragma once

#include <spdlog/sinks/null_sink.h>
#include <spdlog/spdlog.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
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

/// A share reader's target (ReadShare): the shares of 1 to 4 parts, the size choosing how
/// many. Whenever the whole read succeeds, every share read succeeds too and the shares
/// in part order hold the whole read's points, bit for bit; anything else aborts (a finding).
/// `whole(sink)` and `share(part, parts, sink)` read into a collecting sink; `share` returns
/// false when the file cannot be cut (part 0 then reads it whole).
template <class Whole, class Share>
int share_reader(Whole whole, Share share, const std::uint8_t* data, std::size_t size) {
  quiet_log();
  const std::size_t parts = 1 + size % 4;
  const std::string_view file = bytes(data, size);
  std::vector<Vec3> all;
  try {
    io::PointSink sink;
    whole(file, sink);
    all = sink.take();
  } catch (const Error&) {
    for (std::size_t part = 0; part < parts; ++part) expect_clean([&] {
        io::PointSink sink;
        share(file, ReadShare{part, parts}, sink);
      });
    return 0;
  }
  std::vector<Vec3> joined;
  for (std::size_t part = 0; part < parts; ++part) {
    io::PointSink sink;
    try {
      if (!share(file, ReadShare{part, parts}, sink) && part == 0)
        whole(file, sink);
    } catch (const Error&) {
      std::abort();  // the whole file reads: no share may fail
    }
    const std::vector<Vec3> mine = sink.take();
    joined.insert(joined.end(), mine.begin(), mine.end());
  }
  if (joined.size() != all.size() || (!all.empty() && std::memcmp(joined.data(), all.data(), all.size() * sizeof(Vec3)) != 0))
    std::abort();  // the shares are not the whole file
  return 0;
}

}  // namespace crust::fuzz
