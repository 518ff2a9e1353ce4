// The streamed replay (issue 16): the same backward replay of the merge graph as
// replay_merges, region by region along the Morton order of the reduced mesh, with only the
// regions being replayed and their frontier in memory, each finished part streamed out to a
// staged mesh on disk (a streaming mesh in the sense of Isenburg and Lindstrom, "Streaming
// Meshes", 2005: a vertex is written once the first triangle that uses it is finished, and
// leaves memory once no triangle in memory uses it).
//
// Region r loads the reduced triangles within `margin_rings` rings of its reduced vertices,
// then splits its vertices' subtrees (merges in decreasing node order, that is, iterations
// backwards, as the in-memory replay), each split confined to the triangles whose vertices
// have their whole star in memory, with the triangles beyond as walls (VertexSplitter,
// Region::walls); an iteration's splits run in parallel in Morton cells first, confined to
// their cell, and those that reach outside it then one after another. Triangles further than three rings from every vertex of an unfinished
// region are final: they are written and dropped.
//
// It differs from replay_merges in the order of the splits: a region's vertices split while
// the next region's are still merged, where the in-memory replay splits every region's
// vertices of one iteration before the next iteration. The vertex set is the same (every
// original point under a vertex of the reduced mesh); the triangles differ locally, and the
// topology (manifoldness, genus, boundary loops) is the same (tests/decimate/test_streamed_replay.cpp).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <vector>

#include "crust/decimate/decimation.hpp"
#include "crust/grid/disk_grid.hpp"
#include "crust/io/staged_mesh.hpp"
#include "crust/replay/replay.hpp"

namespace crust {

struct StreamedReplayParams {
  std::uint64_t region_points = 4000000;  // original points per region (node weights) at most
  int margin_rings = 2;                    // rings of reduced triangles loaded around a region
  std::size_t cell_splits = 16384;          // an iteration's splits per parallel cell
  std::size_t parallel_min_splits = 32768;  // iterations with fewer splits in a region run sequentially
};

struct StreamedReplayStats {
  std::uint64_t regions = 0, walled_splits = 0;  // splits that found their star beyond memory (not done)
  std::uint64_t peak_vertices_in_memory = 0, peak_triangles_in_memory = 0;
  std::uint64_t parts = 1, deferred_splits = 0;  // in parts: the splits a part left to the border replay
  std::uint64_t border_vertices = 0;             // in the border replay's memory
  // Over the ranks (replay_on_ranks), rank 0's seconds: sending the shares of the merge graph,
  // taking the parts' remainders back, the border replay; and each rank's part alone.
  double share_seconds = 0, gather_seconds = 0, border_seconds = 0;
  std::vector<double> part_seconds;
};

/// A streamed replay's checkpoints (resume after a crash). After every region, the staged
/// files flushed, the replay's state goes to state_files[regions % 2] (the other one keeps
/// the checkpoint before) and region_done(regions, that file) is called. With `resume_from`
/// (such a state file, the staged files at least as long as it says), the replay continues
/// after its region and writes the same bytes as a replay never stopped.
struct StreamedReplayCheckpoints {
  std::array<std::filesystem::path, 2> state_files;
  std::function<void(std::uint32_t regions, const std::filesystem::path& state_file)> region_done;
  std::filesystem::path resume_from;
};

/// As replay_merges, into the staged mesh `vertices_file`/`faces_file` (positions absolute,
/// from the merge graph; restore_staged_positions makes them exact). `stats` receives the
/// replay's figures (as replay_merges gives them; bytes_per_vertex: of the peak in memory).
StagedMesh replay_streamed(const Mesh& reduced, const DecimationResult& decimation, const DiskGrid& grid,
                           const std::filesystem::path& vertices_file, const std::filesystem::path& faces_file,
                           const StreamedReplayParams& params = {}, ReplayStats* stats = nullptr,
                           StreamedReplayStats* streamed = nullptr, const std::vector<std::uint64_t>* left_out = nullptr,
                           const StreamedReplayCheckpoints& checkpoints = {});

/// The same replay in `parts` runs of regions of about equal weight, one after another (what
/// `parts` MPI ranks do at once): each part changes only triangles of its own regions'
/// vertices, and a split that would change another part's is deferred; then the border
/// replay assembles what every part left near the others and splits the deferred vertices.
/// The staged files hold part 0's vertices and triangles, part 1's, ..., then the border's.
/// The vertex set is replay_streamed's (every original point under a vertex of the reduced
/// mesh) and so is the topology; triangles differ near the parts' borders. One part is
/// replay_streamed. Not resumable.
StagedMesh replay_streamed_in_parts(const Mesh& reduced, const DecimationResult& decimation, const DiskGrid& grid,
                                    const std::filesystem::path& vertices_file,
                                    const std::filesystem::path& faces_file, std::uint32_t parts,
                                    const StreamedReplayParams& params = {}, ReplayStats* stats = nullptr,
                                    StreamedReplayStats* streamed = nullptr,
                                    const std::vector<std::uint64_t>* left_out = nullptr);

/// replay_streamed_in_parts with one part per rank of an MPI job, the parts at once (issue
/// 19); every rank calls it. Rank 0 passes the reduced mesh, the decimation and the grid; it
/// sends every other rank the reduced mesh and the merge graph's subtrees of that rank's
/// regions, which the rank keeps in `workdir` (its own work directory; the others pass null
/// pointers). The parts stay where they were replayed: every rank's `kept` holds its part
/// and where it goes in the whole mesh (parts in rank order, then the border), and rank 0's
/// the border replay's records (numbered after every part's vertices), in `workdir`. `ranks`
/// (rank 0): every rank's figures over its part (points: the vertices it wrote).
struct StagedOnRanks {
  StagedMesh part;                                 // this rank's, its faces numbered from 0
  std::uint64_t first_vertex = 0, first_face = 0;  // the part's place in the whole mesh
  StagedMesh border;                               // rank 0: faces numbered in the whole mesh
  std::uint64_t vertices = 0, faces = 0;           // the whole mesh's
  bool wide_index = false;                         // the whole mesh's
};
void replay_on_ranks(const Mesh* reduced, const DecimationResult* decimation, const DiskGrid* grid,
                     const std::filesystem::path& workdir, const StreamedReplayParams& params, StagedOnRanks& kept,
                     ReplayStats* stats = nullptr, StreamedReplayStats* streamed = nullptr,
                     const std::vector<std::uint64_t>* left_out = nullptr, std::vector<RankFigures>* ranks = nullptr);

/// The parts of `kept` gathered on rank 0 (every rank calls it): the whole staged mesh in
/// `vertices_file` and `faces_file`, the bytes replay_streamed_in_parts writes with as many
/// parts; the parts' files are removed. The others get an empty result. The seconds of the
/// gathering and of the concatenation (rank 0) into the pointers given.
StagedMesh gather_on_root(const StagedOnRanks& kept, const std::filesystem::path& workdir,
                          const std::filesystem::path& vertices_file, const std::filesystem::path& faces_file,
                          double* gather_seconds = nullptr, double* concatenate_seconds = nullptr);

}  // namespace crust
