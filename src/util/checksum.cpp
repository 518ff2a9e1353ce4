// The work files' checksum (checksum.hpp).
#include "crust/util/checksum.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <vector>

#include "crust/util/error.hpp"

namespace crust {

void Checksum::add(const char* data, std::size_t n) {
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    std::uint64_t w;
    std::memcpy(&w, data + i, 8);
    mix(w);
  }
  std::uint64_t tail = 0;
  std::memcpy(&tail, data + i, n - i);
  mix(tail ^ (static_cast<std::uint64_t>(n - i) << 56));
}

void Checksum::mix(std::uint64_t w) {
  h ^= w + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
  h *= 0xFF51AFD7ED558CCDull;
  h ^= h >> 33;
}

std::string checksum_hex(std::uint64_t checksum) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(checksum));
  return text;
}

std::uint64_t bytes_checksum(std::string_view bytes) {
  Checksum c;
  for (std::size_t at = 0; at < bytes.size(); at += kChecksumBlock)
    c.add(bytes.data() + at, std::min(kChecksumBlock, bytes.size() - at));
  if (bytes.empty()) c.add(bytes.data(), 0);
  return c.h;
}

std::uint64_t range_checksum(const std::filesystem::path& path, std::uint64_t from, std::uint64_t to) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw resource_error(path.string() + ": cannot read it to check it");
  in.seekg(static_cast<std::streamoff>(from));
  Checksum c;
  std::vector<char> buffer(kChecksumBlock);
  std::uint64_t left = to - from;
  do {
    in.read(buffer.data(), static_cast<std::streamsize>(std::min<std::uint64_t>(left, buffer.size())));
    const auto got = static_cast<std::size_t>(in.gcount());
    c.add(buffer.data(), got);
    left -= got;
    if (got == 0) break;
  } while (left > 0 && in);
  return c.h;
}

std::uint64_t file_checksum(const std::filesystem::path& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw resource_error(path.string() + ": cannot read it to check it (" + ec.message() + ")");
  return range_checksum(path, 0, size);
}

}  // namespace crust
