// The triangles of a mesh file one after another, without the whole mesh in memory (crust
// inspect of a mesh of any size, issue 16): a binary PLY is read through its mapping, a
// tileset tile by tile. Vertices are named by 64-bit keys: a PLY's vertex numbers; a
// tileset's shared grid points (packed exactly when each axis spans fewer than 2^21 grid
// steps, else a 64-bit hash of the three grid indices), so that tiles join where they share
// a vertex, as read_tileset welds them.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>

#include "crust/util/types.hpp"

namespace crust {

using TriangleVisitor = std::function<void(const std::array<std::uint64_t, 3>& keys, const std::array<Vec3, 3>& positions)>;

struct MeshStreamInfo {
  std::uint64_t vertices = 0;   // the file's vertex count (0 for a tileset: those referenced)
  std::uint64_t triangles = 0;  // as the header or tileset.json says
  bool streams = false;         // read without holding it whole (binary PLY, tileset)
};

/// What stream_mesh_triangles would read (from the header or tileset.json only). Throws
/// crust::Error (input) naming the file.
MeshStreamInfo mesh_stream_info(const std::filesystem::path& path);

/// Calls visit(keys, absolute positions) for every triangle of the mesh (polygons as fans).
/// Formats that do not stream (ASCII PLY, OFF, OBJ, one .drc) are read whole first. Throws
/// crust::Error (input) naming the file for a malformed one.
void stream_mesh_triangles(const std::filesystem::path& path, const TriangleVisitor& visit);

}  // namespace crust
