// crust inspect of a mesh of any size (issue 16): the same figures as inspect_mesh, from the
// triangles streamed in once, within a memory allowance. Topology comes from external sorts
// (util/external_sort.hpp) of the half-edges (edges: boundary, non-manifold, inconsistent;
// components), of the corners by vertex (referenced vertices, fans: non-manifold vertices)
// and of the sorted vertex triples (duplicate triangles). In memory: 5 bytes per triangle
// (a union-find with orientation parity: components and orientability), the boundary edges,
// and a reservoir of triangles for the distances.
//
// Vertices are named by 64-bit keys (a file's vertex number, or a tileset's grid point), so
// that the tiles of a tileset join where they share a grid point.
//
// Distances on a sample: the mesh's samples are drawn on a uniform reservoir of its
// triangles (at least `samples` of them, by area among those); the reference's samples get
// their exact distance to the mesh from AABB trees over consecutive batches of the streamed
// triangles (the minimum over the batches).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>

#include "crust/mesh/inspect.hpp"
#include "crust/util/types.hpp"

namespace crust {

class StreamedInspector {
 public:
  /// `scratch`: a directory for the sort runs; `memory_bytes`: what the sorts and the batches
  /// may hold; `vertices`: the vertex count of the file (0: those referenced, as a tileset's);
  /// `triangles`: how many are expected (the union-find is sized for them at once).
  /// options.input_points is not used (see add_input_point).
  StreamedInspector(const std::filesystem::path& scratch, std::size_t memory_bytes, const InspectOptions& options,
                    std::uint64_t vertices = 0, std::uint64_t triangles = 0);
  ~StreamedInspector();
  StreamedInspector(const StreamedInspector&) = delete;
  StreamedInspector& operator=(const StreamedInspector&) = delete;

  /// The next triangle: its vertices' keys and absolute positions.
  void add(const std::array<std::uint64_t, 3>& keys, const std::array<Vec3, 3>& positions);
  /// Before the first add: the inspection will count the input points that are vertices
  /// (used_input_fraction): every vertex position is keyed on the grid of
  /// options.input_tolerance (position_key), to be matched with add_input_point's keys.
  void match_inputs();
  /// An input point's position key (position_key with options.input_tolerance).
  void add_input_point(const std::array<std::int64_t, 3>& position_key);
  Inspection finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The key add_input_point matches: the position on a grid of `step` (0: the exact doubles).
std::array<std::int64_t, 3> position_key(const Vec3& p, double step);

}  // namespace crust
