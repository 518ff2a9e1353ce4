// Internal: a streamed replay in parts (issue 19: one part per MPI rank). The regions are cut
// into runs of about equal weight; each part replays its run (StreamedReplay with a
// PartRange that defers), changing only triangles of its own vertices and writing its own
// staged mesh; what it leaves in memory near other parts' vertices and its deferred splits is
// its remainder. The border replay assembles every part's remainder into one mesh, splits
// what is still merged there, and writes the rest after the parts' staged meshes.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "crust/decimate/merge_graph.hpp"
#include "crust/io/staged_mesh.hpp"
#include "crust/replay/streamed_replay.hpp"
#include "crust/decimate/decimation.hpp"
#include "crust/replay/replay.hpp"
#include "io/mapped_file.hpp"
#include "replay/corner_mesh.hpp"
#include "replay/replay_setup.hpp"
#include "replay/streamed_run.hpp"
#include "replay/streamed_state.hpp"

namespace crust::replay {

/// The key of a vertex of a part that is no reduced vertex (a reduced vertex's key is its
/// number in the reduced mesh): part << 32 | its number in the part's memory, with this bit.
inline constexpr std::uint64_t kNewVertexKey = std::uint64_t{1} << 63;

/// What a part leaves for the border replay: the triangles in its memory with at least one
/// vertex of its own, and their vertices. A vertex of another part's region is there as the
/// part loaded it; its own part's copy of it is the one that counts.
struct Remainder {
  std::vector<std::uint64_t> key;
  std::vector<std::uint32_t> node;      // per vertex: its merge graph node now
  std::vector<std::uint32_t> out_id;    // its number in the part's staged mesh, or kNoVertex
  std::vector<std::uint32_t> frontier;  // its edges to triangles not in the part's memory
  std::vector<std::uint8_t> own;        // 1: of this part's regions
  std::vector<std::uint32_t> corners;   // 3 per triangle: numbers of the vertices above
};

Remainder remainder_of(const StreamedReplay& part, std::uint32_t part_number);

/// Writes and reads a remainder (a binary archive). Throws crust::Error naming the file.
void save_remainder(const std::filesystem::path& path, const Remainder& r);
Remainder load_remainder(const std::filesystem::path& path);

/// The first region of each of `parts` runs of regions of about equal weight (node weights)
/// and, last, the region count; a part may be empty when there are fewer regions than parts.
std::vector<std::uint32_t> part_cuts(const CornerMesh& m0, const std::vector<std::uint32_t>& region_start,
                                     std::uint32_t parts);

/// The border replay's state: the parts' remainders as one mesh in memory (a vertex once, by
/// key, with its own part's node, frontier and output number plus that part's
/// `vertex_offsets` entry; a triangle of one part's own vertices from that part, a triangle
/// across parts, unchanged by all, once), every vertex owned by `region`.
StreamedState border_state(const std::vector<Remainder>& parts, const std::vector<std::uint64_t>& vertex_offsets,
                           std::uint32_t region, std::size_t reduced_vertices, std::size_t reduced_triangles);

/// What every streamed replay starts from on rank 0 (or in one process): the merge graph,
/// its mapped nodes, and the reduced mesh's table in Morton order (regions are runs of it).
struct StreamedSetup {
  StreamedSetup(const Mesh& reduced, const DecimationResult& decimation, const std::vector<std::uint64_t>* left_out);
  MergeGraphReader graph;
  io::MappedFile node_map;
  ReducedTable table;
};

/// The replay's figures from a run's (or the parts' and the border's) totals.
void report_replay(const StagedMesh& staged, const StreamedSetup& setup, const RunTotals& t,
                   const DecimationResult& decimation, const std::vector<std::uint64_t>* left_out, ReplayStats* stats_out);

/// What every part and the border replay read: the reduced mesh's table (Morton order), the
/// merge graph, and where the leaves' positions and input indices come from.
struct PartsInput {
  CornerMesh& m0;
  const MergeGraphReader& graph;
  std::filesystem::path merges_path;
  std::uint64_t leaves;
  Vec3 origin;
  InputIndexOf input_index;
  StreamedReplayParams params;
};

struct PartResult {
  StagedMesh staged;  // the part's own staged files
  Remainder remainder;
  RunTotals totals;
};

/// Part `p` of the replay (regions [cuts[p], cuts[p + 1])) into its own staged files.
PartResult replay_part(const PartsInput& in, const std::vector<std::uint32_t>& cuts, std::uint32_t p,
                       const std::filesystem::path& vertices_file, const std::filesystem::path& faces_file);

/// The border replay of the parts' `remainders` (their staged meshes appended to `out`
/// already, part p's first vertex at `vertex_offsets[p]`; `regions` in all), appended to `out`.
RunTotals replay_border(const PartsInput& in, std::uint32_t regions, const std::vector<Remainder>& remainders,
                        const std::vector<std::uint64_t>& vertex_offsets, StagedMeshWriter& out);

/// A replay in parts' figures (its timings left as they are): `totals` over the parts and
/// the border, `border` the border replay's own.
void record_parts(StreamedReplayStats& s, std::uint64_t regions, std::uint64_t parts, const RunTotals& totals,
                  const RunTotals& border);

}  // namespace crust::replay
