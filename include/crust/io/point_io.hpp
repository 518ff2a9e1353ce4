// Point readers. The format follows the file extension (case-insensitive):
//   .ply             ASCII, binary little and big endian; float/double/int x,y,z among any
//                    other vertex properties; other elements are skipped.
//   .xyz .pts .txt .csv  text, whitespace or comma separated, extra columns ignored,
//                    lines starting with '#' and empty lines skipped.
//   .off             the vertices of an OFF mesh (faces ignored).
//   .obj             the `v` lines of an OBJ file.
//   .las             ASPRS LAS 1.0-1.4, uncompressed, point data record formats 0-10
//                    (.laz is rejected with a hint to decompress it first).
// Non-finite points are dropped and counted. A truncated or malformed file throws
// crust::Error (kind input) whose message names the file and what is wrong.
#pragma once

#include <filesystem>

#include "crust/util/types.hpp"

namespace crust {

PointCloud read_points(const std::filesystem::path& path);

}  // namespace crust
