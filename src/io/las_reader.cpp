// ASPRS LAS 1.0-1.4 point reader (uncompressed, point data record formats 0-10): the
// int32 X, Y, Z at the start of every record, scaled and offset by the public header.
#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <utility>

#include "crust/error.hpp"
#include "io/readers.hpp"

namespace crust::io {

namespace {

// Public header layout (little endian), offsets in bytes.
constexpr std::size_t kVersionMajor = 24;
constexpr std::size_t kVersionMinor = 25;
constexpr std::size_t kHeaderSize = 94;
constexpr std::size_t kOffsetToPoints = 96;
constexpr std::size_t kFormatId = 104;
constexpr std::size_t kRecordLength = 105;
constexpr std::size_t kLegacyCount = 107;
constexpr std::size_t kScale = 131;
constexpr std::size_t kOffset = 155;
constexpr std::size_t kMinHeaderSize = 227;  // LAS 1.0-1.2
constexpr std::size_t kCount64 = 247;        // LAS 1.4: number of point records (uint64)

// Minimum record length of point data record formats 0-10.
constexpr std::array<std::size_t, 11> kMinRecordLength{20, 28, 26, 34, 57, 63,
                                                        30, 36, 38, 59, 67};

/// Reads a little-endian T at `pos`; the caller checked the bounds.
template <class T>
T get(std::string_view data, std::size_t pos) {
  std::array<unsigned char, sizeof(T)> bytes;
  std::memcpy(bytes.data(), data.data() + pos, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) {
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
  }
  T v;
  std::memcpy(&v, bytes.data(), sizeof(T));
  return v;
}

Vec3 get_vec3(std::string_view data, std::size_t pos) {
  return {get<double>(data, pos), get<double>(data, pos + 8), get<double>(data, pos + 16)};
}

}  // namespace

void read_las(const std::string& file, std::string_view data, PointSink& points) {
  if (data.size() < 4 || data.substr(0, 4) != "LASF") {
    throw input_error(file, "not a LAS file (signature is not 'LASF')");
  }
  if (data.size() < kMinHeaderSize) {
    throw input_error(file, "truncated: the LAS public header needs " +
                                std::to_string(kMinHeaderSize) + " bytes, file holds " +
                                std::to_string(data.size()));
  }
  const unsigned major = get<std::uint8_t>(data, kVersionMajor);
  const unsigned minor = get<std::uint8_t>(data, kVersionMinor);
  const std::size_t header_size = get<std::uint16_t>(data, kHeaderSize);
  const std::uint64_t point_offset = get<std::uint32_t>(data, kOffsetToPoints);
  const unsigned format = get<std::uint8_t>(data, kFormatId) & 0x3Fu;
  const std::size_t record_length = get<std::uint16_t>(data, kRecordLength);
  if (header_size < kMinHeaderSize || header_size > data.size()) {
    throw input_error(file, "invalid LAS header size " + std::to_string(header_size));
  }
  if (format >= kMinRecordLength.size()) {
    throw input_error(file, "unsupported LAS point data record format " +
                                std::to_string(format) + " (supported: 0-10)");
  }
  if (record_length < kMinRecordLength[format]) {
    throw input_error(file, "LAS point data record length " + std::to_string(record_length) +
                                " is smaller than the " +
                                std::to_string(kMinRecordLength[format]) +
                                " bytes of point data record format " + std::to_string(format));
  }
  std::uint64_t count = get<std::uint32_t>(data, kLegacyCount);
  if ((major > 1 || (major == 1 && minor >= 4)) && header_size >= kCount64 + 8) {
    const std::uint64_t count64 = get<std::uint64_t>(data, kCount64);
    if (count64 != 0 || count == 0) count = count64;
  }
  const std::uint64_t available =
      point_offset < data.size() ? (data.size() - point_offset) / record_length : 0;
  if (available < count) {
    throw input_error(file, "truncated: header announces " + std::to_string(count) +
                                " points, file holds " + std::to_string(available) +
                                " at byte offset " + std::to_string(point_offset));
  }
  const Vec3 scale = get_vec3(data, kScale);
  const Vec3 offset = get_vec3(data, kOffset);
  points.expect(count);
  for (std::uint64_t i = 0; i < count; ++i) {
    const std::size_t pos = point_offset + i * record_length;
    points.add({get<std::int32_t>(data, pos) * scale.x + offset.x,
                get<std::int32_t>(data, pos + 4) * scale.y + offset.y,
                get<std::int32_t>(data, pos + 8) * scale.z + offset.z});
  }
}

}  // namespace crust::io
