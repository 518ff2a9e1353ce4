// A mesh staged on disk as it is streamed out (the streamed replay, issue 16): vertices and
// triangles appended to two files in the work directory as regions are finished, so that no
// stage holds the whole output mesh in memory. The files are then turned into the output
// (binary PLY by concatenation, a tileset by consecutive runs of triangles) or, when small,
// read back as one Mesh.
//
//   vertices file: per vertex {float64 x, y, z (absolute); uint64 input index or kNoInputIndex}
//   faces file:    per triangle {uint32 a, b, c} (vertex numbers in the vertices file)
// Native byte order; the files live only in the work directory.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>

#include "crust/io/mesh_io.hpp"
#include "crust/io/output_params.hpp"
#include "crust/io/point_stream.hpp"
#include "crust/util/types.hpp"

namespace crust {

struct StagedVertex {
  double x, y, z;
  std::uint64_t input_index;
};

struct StagedFace {
  std::uint32_t v[3];
};

struct StagedMesh {
  std::filesystem::path vertices, faces;
  std::uint64_t vertex_count = 0, face_count = 0;
  Bounds bounds;  // of the vertices
  bool wide_index = false;  // an input index >= 2^32 - 1
};

/// Appends vertices and triangles to the two files of a staged mesh (buffered). Throws
/// crust::Error (resource) naming the file when a write fails.
class StagedMeshWriter {
 public:
  /// New files; or, with `so_far` (counts, bounds and wide index of a checkpoint), the existing
  /// files continued after its records, anything after them cut off. `numbered_from`: the
  /// number of the first vertex written (vertices() counts from it; the files and so_far()
  /// hold only what is written), for records that follow other files' vertices in one mesh.
  StagedMeshWriter(const std::filesystem::path& vertices, const std::filesystem::path& faces,
                   const StagedMesh* so_far = nullptr, std::uint64_t numbered_from = 0);
  ~StagedMeshWriter();
  StagedMeshWriter(const StagedMeshWriter&) = delete;
  StagedMeshWriter& operator=(const StagedMeshWriter&) = delete;
  /// The number the next vertex gets.
  std::uint64_t vertices() const;
  std::uint64_t faces() const;
  void vertex(const StagedVertex& v);
  void face(const StagedFace& f);
  /// Writes what is buffered (a checkpoint).
  void flush();
  /// The records so far: counts, bounds, wide index.
  const StagedMesh& so_far() const;
  /// Flushes and closes both files.
  StagedMesh finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Appends `part`'s vertices and triangles to `out`, the triangles renumbered after the
/// vertices `out` had (a replay in parts, border_replay.hpp); with `as_numbered`, the
/// triangles as they are (a part numbered after `out`'s vertices already, which it may name
/// too: the border replay's). Throws crust::Error (input) naming a part file that is shorter
/// than its counts or a triangle naming a vertex that is not there.
void append_staged_mesh(StagedMeshWriter& out, const StagedMesh& part, bool as_numbered = false);

/// The staged mesh as one mesh in memory (origin 0).
Mesh read_staged_mesh(const StagedMesh& staged);

/// Puts every vertex with an input index back on its exact input point, as
/// restore_input_positions does for a Mesh: one pass over the input per window of vertices
/// whose records fit `window_bytes` (gathered in memory, then written over the records in
/// order); the index from input record to vertex lives in a file under `workdir` (4 bytes
/// per input record, mapped, not private memory). Returns the number of vertices set.
/// Throws crust::Error (input) when an index is no longer a finite record of the stream.
std::uint64_t restore_staged_positions(StagedMesh& staged, PointStream& stream, const std::filesystem::path& workdir,
                                       std::uint64_t window_bytes = std::uint64_t{512} << 20);

/// Binary PLY of the staged mesh, in the layout write_mesh gives a Mesh (double positions,
/// the input index when params.input_index, int32 face lists), streamed from the two files.
void write_staged_ply(const std::filesystem::path& path, const StagedMesh& staged, const OutputParams& params);

}  // namespace crust
