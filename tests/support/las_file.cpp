#include "support/las_file.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>

namespace crust::test {

namespace {

/// Writes `v` little endian at `pos` of `bytes`.
template <class T>
void put(std::string& bytes, std::size_t pos, T v) {
  auto raw = std::bit_cast<std::array<char, sizeof(T)>>(v);
  if constexpr (std::endian::native == std::endian::big) std::reverse(raw.begin(), raw.end());
  bytes.replace(pos, raw.size(), raw.data(), raw.size());
}

}  // namespace

std::string las_bytes(const LasSpec& s) {
  const std::size_t header = s.minor >= 4 ? 375 : (s.minor == 3 ? 235 : 227);
  std::string b(header, '\0');
  b.replace(0, 4, s.signature);
  put<std::uint8_t>(b, 24, static_cast<std::uint8_t>(s.major));
  put<std::uint8_t>(b, 25, static_cast<std::uint8_t>(s.minor));
  put<std::uint16_t>(b, 94, static_cast<std::uint16_t>(header));
  put<std::uint32_t>(b, 96, s.point_offset != kNone ? s.point_offset : static_cast<std::uint32_t>(header));
  put<std::uint8_t>(b, 104, static_cast<std::uint8_t>(s.format));
  put<std::uint16_t>(b, 105, static_cast<std::uint16_t>(s.record_length));
  const auto n = static_cast<std::uint32_t>(s.records.size());
  put<std::uint32_t>(b, 107, s.legacy_count != kNone ? s.legacy_count : (s.minor >= 4 ? 0 : n));
  for (int i = 0; i < 3; ++i) {
    put<double>(b, 131 + 8 * static_cast<std::size_t>(i), s.scale[i]);
    put<double>(b, 155 + 8 * static_cast<std::size_t>(i), s.offset[i]);
  }
  if (s.minor >= 4) put<std::uint64_t>(b, 247, s.count64 != kNone ? s.count64 : n);
  for (const LasRecord& r : s.records) {
    std::string rec(s.record_length, '\x5a');  // attributes and extra bytes: filler
    put(rec, 0, r.x);
    put(rec, 4, r.y);
    put(rec, 8, r.z);
    b += rec;
  }
  return b;
}

std::vector<Vec3> las_positions(const LasSpec& s) {
  std::vector<Vec3> out;
  for (const LasRecord& r : s.records) {
    out.push_back({r.x * s.scale.x + s.offset.x, r.y * s.scale.y + s.offset.y, r.z * s.scale.z + s.offset.z});
  }
  return out;
}

}  // namespace crust::test
