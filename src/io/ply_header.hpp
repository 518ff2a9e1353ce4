// Internal: the header of a PLY file (format, elements, properties) and its parser.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace crust::io {

enum class PlyFormat { ascii, binary_little_endian, binary_big_endian };

enum class PlyType : std::uint8_t { int8, uint8, int16, uint16, int32, uint32, float32, float64 };

std::size_t type_size(PlyType type);

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::float32;  // the item type for a list
  bool is_list = false;
  PlyType count_type = PlyType::uint8;  // lists only
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;

  bool has_lists() const;
  /// Bytes per record in a binary file; only meaningful without list properties.
  std::size_t record_size() const;
  /// Index of the property called `name`, or -1.
  int find(std::string_view property) const;
};

struct PlyHeader {
  PlyFormat format = PlyFormat::ascii;
  std::vector<PlyElement> elements;
  std::size_t data_offset = 0;   // first byte after the end_header line
  std::size_t header_lines = 0;  // number of lines up to and including end_header
};

/// Parses the header at the start of `data`. Throws crust::Error (input) naming `file`:
/// "missing ply magic", or "malformed header at line N: ..." naming the line.
PlyHeader parse_ply_header(const std::string& file, std::string_view data);

}  // namespace crust::io
