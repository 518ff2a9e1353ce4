// Hand-built LAS files for reader and CLI tests: a 1.0-1.2 (227-byte), 1.3 (235-byte) or 1.4
// (375-byte) public header, then the records. Every header field can be set, to build malformed files.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "crust/util/types.hpp"

namespace crust::test {

struct LasRecord {
  std::int32_t x, y, z;
};

struct LasSpec {
  int major = 1;
  int minor = 2;
  unsigned format = 0;
  std::size_t record_length = 20;
  std::vector<LasRecord> records;
  std::uint32_t legacy_count = kNone;  // kNone: records.size() (0 for 1.4)
  std::uint64_t count64 = kNone;       // kNone: records.size()
  std::uint32_t point_offset = kNone;  // kNone: the header size
  Vec3 scale{0.001, 0.001, 0.001};
  Vec3 offset{500000, 5000000, 0};
  std::string signature = "LASF";
};

/// The bytes of the file `spec` describes.
std::string las_bytes(const LasSpec& spec);

/// The coordinates a reader must give for the records of `spec`.
std::vector<Vec3> las_positions(const LasSpec& spec);

}  // namespace crust::test
