// Helpers for the io tests: file contents, binary encoding, error messages. Scratch
// directories come from support/test_data.hpp (crust::test::TempDir).
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "crust/util/error.hpp"
#include "crust/util/types.hpp"
#include "support/test_data.hpp"

namespace crust::test::io {

namespace fs = std::filesystem;

/// Names of the entries of `dir` (hidden ones included), sorted.
inline std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

inline void write_file(const fs::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(out.good()) << path;
}

inline std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// Appends `v` in binary, little or big endian.
template <class T>
void append_binary(std::string& out, T v, bool big_endian) {
  auto bytes = std::bit_cast<std::array<char, sizeof(T)>>(v);
  if (big_endian != (std::endian::native == std::endian::big))
    std::reverse(bytes.begin(), bytes.end());
  out.append(bytes.data(), bytes.size());
}

/// Runs `f`, which must throw crust::Error of `kind`; returns its message.
template <class F>
std::string error_message(F&& f, Error::Kind kind = Error::Kind::input) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(static_cast<int>(e.kind()), static_cast<int>(kind)) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no crust::Error thrown";
  return {};
}

}  // namespace crust::test::io

namespace crust {

/// Lets GoogleTest print Vec3 values in failure messages.
inline void PrintTo(const Vec3& v, std::ostream* os) {
  *os << "(" << v.x << ", " << v.y << ", " << v.z << ")";
}

}  // namespace crust

namespace crust::test::io {

/// EXPECT_TRUE(contains(message, "truncated")) prints both strings when it fails.
inline ::testing::AssertionResult contains(std::string_view text, std::string_view part) {
  if (text.find(part) != std::string_view::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

}  // namespace crust::test::io
