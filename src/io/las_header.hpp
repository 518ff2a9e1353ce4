// Internal: the public header of an ASPRS LAS 1.0-1.4 file, read and validated field by field.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "crust/util/types.hpp"

namespace crust::io {

struct LasHeader {
  unsigned version_major = 1, version_minor = 0;
  std::size_t header_size = 0;    // bytes of the public header
  std::uint64_t point_offset = 0;  // first byte of the point records
  unsigned format = 0;            // point data record format, 0-10
  std::size_t record_length = 0;  // bytes per point record
  std::uint64_t count = 0;        // point records (the 64-bit count from LAS 1.4 on)
  Vec3 scale, offset;             // X = record.x * scale.x + offset.x, ...
  std::string count_warning;      // LAS 1.4: the legacy and 64-bit counts disagree (both named)
};

/// Reads the public header at the start of `data` and checks every field the reader relies
/// on: signature, version (1.0-1.4), header size (the version's minimum, within the file),
/// offset to point data (not inside the header), point data record format (0-10) and
/// length (the format's minimum), point count (the records fit in the file), scale factors
/// (finite, non-zero) and offsets (finite). Throws crust::Error (input) naming `file` and
/// the field.
LasHeader parse_las_header(const std::string& file, std::string_view data);

}  // namespace crust::io
