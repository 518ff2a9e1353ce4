// ASPRS LAS 1.0-1.4 point reader (uncompressed, point data record formats 0-10): the
// int32 X, Y, Z at the start of every record, scaled and offset by the public header
// (las_header.cpp reads and validates it).
#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <utility>

#include "io/las_header.hpp"
#include "io/readers.hpp"

namespace crust::io {

namespace {

/// Reads a little-endian int32 at `pos`; the header check ensured the bounds.
std::int32_t get_int32(std::string_view data, std::size_t pos) {
  std::array<unsigned char, 4> bytes;
  std::memcpy(bytes.data(), data.data() + pos, 4);
  if constexpr (std::endian::native == std::endian::big) {
    std::swap(bytes[0], bytes[3]);
    std::swap(bytes[1], bytes[2]);
  }
  return std::bit_cast<std::int32_t>(bytes);
}

void read_las_records(const LasHeader& h, std::string_view data, std::uint64_t first, std::uint64_t last,
                      PointSink& points) {
  points.expect(last - first);
  for (std::uint64_t i = first; i < last; ++i) {
    const std::size_t pos = h.point_offset + i * h.record_length;
    points.add({get_int32(data, pos) * h.scale.x + h.offset.x,
                get_int32(data, pos + 4) * h.scale.y + h.offset.y,
                get_int32(data, pos + 8) * h.scale.z + h.offset.z});
  }
}

}  // namespace

void read_las(const std::string& file, std::string_view data, PointSink& points) {
  const LasHeader h = parse_las_header(file, data);
  if (!h.count_warning.empty()) points.warn(h.count_warning);
  read_las_records(h, data, 0, h.count, points);
}

void read_las_share(const std::string& file, std::string_view data, const ReadShare& share, PointSink& points) {
  const LasHeader h = parse_las_header(file, data);  // checks that the file holds every record
  if (share.part + 1 == share.parts && !h.count_warning.empty()) points.warn(h.count_warning);  // once
  read_las_records(h, data, share_begin(h.count, share, share.part), share_begin(h.count, share, share.part + 1),
                   points);
}

}  // namespace crust::io
