// A 64-bit checksum of bytes, for finding truncated or changed work files (not a
// cryptographic hash): mixing of 8-byte words, fed in blocks of 1 MiB, so that the checksum
// of bytes in memory equals that of the same bytes read from a file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace crust {

struct Checksum {
  std::uint64_t h = 0x9E3779B97F4A7C15ull;
  /// One block (the result depends on where blocks end: bytes_checksum and file_checksum use 1 MiB).
  void add(const char* data, std::size_t n);
  void mix(std::uint64_t w);
};

inline constexpr std::size_t kChecksumBlock = std::size_t{1} << 20;

std::uint64_t bytes_checksum(std::string_view bytes);
/// A checksum as 16 lower-case hex digits (manifests, names).
std::string checksum_hex(std::uint64_t checksum);
/// Throws crust::Error (resource) naming the file when it cannot be read.
std::uint64_t file_checksum(const std::filesystem::path& path);
/// The checksum of bytes [from, to) of `path`, as bytes_checksum of them.
std::uint64_t range_checksum(const std::filesystem::path& path, std::uint64_t from, std::uint64_t to);

}  // namespace crust
