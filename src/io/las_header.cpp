// The LAS public header (little endian), validated field by field.
#include "io/las_header.hpp"

#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <utility>

#include "crust/util/error.hpp"
#include "io/text_scan.hpp"

namespace crust::io {

namespace {

// Public header layout, offsets in bytes.
constexpr std::size_t kVersionMajor = 24;
constexpr std::size_t kVersionMinor = 25;
constexpr std::size_t kHeaderSize = 94;
constexpr std::size_t kOffsetToPoints = 96;
constexpr std::size_t kFormatId = 104;
constexpr std::size_t kRecordLength = 105;
constexpr std::size_t kLegacyCount = 107;
constexpr std::size_t kScale = 131;
constexpr std::size_t kOffset = 155;
constexpr std::size_t kCount64 = 247;  // LAS 1.4: number of point records (uint64)

// Minimum public header size of LAS 1.0-1.2, 1.3 and 1.4.
constexpr std::size_t kMinHeaderSize = 227;
constexpr std::array<std::size_t, 5> kVersionHeaderSize{227, 227, 227, 235, 375};

// Minimum record length of point data record formats 0-10.
constexpr std::array<std::size_t, 11> kMinRecordLength{20, 28, 26, 34, 57, 63,
                                                        30, 36, 38, 59, 67};

constexpr std::array<char, 3> kAxes{'X', 'Y', 'Z'};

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

/// "bad LAS header field 'offset to point data' (100): inside the 227-byte header".
[[noreturn]] void bad_field(const std::string& file, const std::string& field,
                            const std::string& value, const std::string& what) {
  throw input_error(file, "bad LAS header field '" + field + "' (" + value + "): " + what);
}

void check_version(const std::string& file, const LasHeader& h) {
  if (h.version_major != 1 || h.version_minor > 4) {
    bad_field(file, "version", std::to_string(h.version_major) + "." + std::to_string(h.version_minor),
              "supported versions are 1.0-1.4");
  }
}

void check_sizes(const std::string& file, const LasHeader& h, std::size_t file_size) {
  const std::size_t min_header = kVersionHeaderSize[h.version_minor];
  if (h.header_size < min_header) {
    bad_field(file, "header size", std::to_string(h.header_size),
              "LAS " + std::to_string(h.version_major) + "." + std::to_string(h.version_minor) +
                  " needs at least " + std::to_string(min_header) + " bytes");
  }
  if (h.header_size > file_size) {
    throw input_error(file, "truncated: the LAS header size is " + std::to_string(h.header_size) +
                                " bytes, the file holds " + std::to_string(file_size));
  }
  if (h.point_offset < h.header_size) {
    bad_field(file, "offset to point data", std::to_string(h.point_offset),
              "inside the " + std::to_string(h.header_size) +
                  "-byte public header (it must be at least the header size)");
  }
  if (h.format >= kMinRecordLength.size()) {
    throw input_error(file, "unsupported LAS point data record format " + std::to_string(h.format) +
                                " (supported: 0-10)");
  }
  if (h.record_length < kMinRecordLength[h.format]) {
    throw input_error(file, "LAS point data record length " + std::to_string(h.record_length) +
                                " is smaller than the " + std::to_string(kMinRecordLength[h.format]) +
                                " bytes of point data record format " + std::to_string(h.format));
  }
  const std::uint64_t available =
      h.point_offset < file_size ? (file_size - h.point_offset) / h.record_length : 0;
  if (available < h.count) {
    throw input_error(file, "truncated: header announces " + std::to_string(h.count) +
                                " points, file holds " + std::to_string(available) +
                                " at byte offset " + std::to_string(h.point_offset));
  }
}

void check_transform(const std::string& file, const LasHeader& h) {
  for (std::size_t i = 0; i < 3; ++i) {
    const std::string axis(1, kAxes[i]);
    if (!std::isfinite(h.scale[i]) || h.scale[i] == 0) {
      bad_field(file, axis + " scale factor", number_text(h.scale[i]),
                "it must be a finite non-zero number");
    }
    if (!std::isfinite(h.offset[i])) {
      bad_field(file, axis + " offset", number_text(h.offset[i]), "it must be a finite number");
    }
  }
}

}  // namespace

LasHeader parse_las_header(const std::string& file, std::string_view data) {
  if (data.size() < 4 || data.substr(0, 4) != "LASF") {
    throw input_error(file, "not a LAS file (signature is not 'LASF')");
  }
  if (data.size() < kMinHeaderSize) {
    throw input_error(file, "truncated: the LAS public header needs " +
                                std::to_string(kMinHeaderSize) + " bytes, file holds " +
                                std::to_string(data.size()));
  }
  LasHeader h;
  h.version_major = get<std::uint8_t>(data, kVersionMajor);
  h.version_minor = get<std::uint8_t>(data, kVersionMinor);
  check_version(file, h);
  h.header_size = get<std::uint16_t>(data, kHeaderSize);
  h.point_offset = get<std::uint32_t>(data, kOffsetToPoints);
  h.format = get<std::uint8_t>(data, kFormatId) & 0x3Fu;  // bits 6, 7: compression
  h.record_length = get<std::uint16_t>(data, kRecordLength);
  h.count = get<std::uint32_t>(data, kLegacyCount);
  if (h.version_minor >= 4 && h.header_size >= kCount64 + 8 && data.size() >= kCount64 + 8) {
    const std::uint64_t count64 = get<std::uint64_t>(data, kCount64);
    if (h.count != 0 && count64 != 0 && count64 != h.count) {
      const std::uint64_t held = h.point_offset < data.size() && h.record_length > 0
                                     ? (data.size() - h.point_offset) / h.record_length
                                     : 0;
      h.count_warning = file + ": the LAS 1.4 header's point counts disagree: the legacy count says " +
                        std::to_string(h.count) + ", the 64-bit count " + std::to_string(count64) +
                        "; the file holds " + std::to_string(held) + " records: reading the " +
                        std::to_string(count64) + " of the 64-bit count (the LAS 1.4 one), " +
                        (held > count64 ? std::to_string(held - count64) + " records after them are left out"
                                        : std::string("every record"));
    }
    if (count64 != 0 || h.count == 0) h.count = count64;
  }
  check_sizes(file, h, data.size());
  h.scale = get_vec3(data, kScale);
  h.offset = get_vec3(data, kOffset);
  check_transform(file, h);
  return h;
}

}  // namespace crust::io
