// Internal: the streamed replay's run over its regions (streamed_replay.hpp), as a whole or as
// one part of it (a run of regions, border_replay.hpp). The reduced mesh (m0, every vertex in
// Morton order and given a region) and the part of the full-resolution mesh in memory (s.w),
// with the maps between them.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <vector>

#include "crust/decimate/merge_graph.hpp"
#include "crust/io/staged_mesh.hpp"
#include "crust/replay/streamed_replay.hpp"
#include "replay/corner_mesh.hpp"
#include "replay/streamed_state.hpp"
#include "replay/vertex_split.hpp"

namespace crust::replay {

/// The input index of leaf node `leaf` (the first grid's record index of it).
using InputIndexOf = std::function<std::uint64_t(std::uint64_t leaf)>;

/// The regions a run replays: [first, end). A part (`defer`) of a replay spread over several
/// runs owns only its regions' vertices: a triangle with a vertex of another part's region is
/// never changed, a split that would change one is deferred (its vertex stays merged), and
/// what is near another part's vertices or a deferred one stays in memory at the end, for the
/// border replay (border_replay.hpp).
struct PartRange {
  std::uint32_t first = 0, end = UINT32_MAX;
  bool defer = false;
};

/// A run's figures, added up over the parts of a replay (peaks: the largest).
struct RunTotals {
  SplitStats splits;
  std::uint64_t retried = 0, walled = 0, deferred = 0, folds = 0, leaf_vertices = 0, peak_vertices = 0,
                peak_triangles = 0, peak_bytes = 0;
  RunTotals& operator+=(const RunTotals& o);
};

class StreamedReplay {
 public:
  StreamedReplay(CornerMesh& m0, const MergeGraphReader& graph, const std::filesystem::path& merges_path,
                 std::uint64_t leaves, const Vec3& origin, InputIndexOf input_index, StagedMeshWriter& out,
                 const StreamedReplayParams& params, StreamedState state, PartRange part = {});

  /// The regions after s.regions_done (none done: a fresh state) of the part, a checkpoint
  /// after each.
  void run(const StreamedReplayCheckpoints& checkpoints);
  /// The border replay: the state holds every part's remainder (one region past the last);
  /// splits every merged vertex in it down to its leaves, unfolds, and writes everything.
  void finish_border();

  RunTotals totals() const;
  std::uint64_t regions() const { return region_start_.size() - 1; }
  std::uint64_t deferred() const { return deferred_; }
  const StreamedState& state() const { return s_; }
  const std::vector<std::uint32_t>& region_start() const { return region_start_; }
  /// Whether vertex v in memory belongs to another part's region.
  bool barred(std::uint32_t v) const { return part_.defer && (s_.owner[v] < part_.first || s_.owner[v] >= part_.end); }

 private:
  struct PendingSplit {
    std::uint32_t v, w, t;  // the vertex, its new vertex's and triangles' slots
  };

  void load(std::uint32_t r);
  std::uint32_t vertex_for(std::uint32_t u);
  void add_vertex(CompactNodeId node, std::uint32_t region);
  void load_triangle(std::uint32_t t0);
  void split_vertices(std::uint32_t r, const std::vector<std::uint32_t>& vertices);
  std::vector<std::uint32_t> split_iteration(std::uint32_t r, std::vector<std::uint32_t>& vertices);
  bool split(VertexSplitter& s, const PendingSplit& p, const Region* region);
  bool unfinished(std::uint32_t v, std::uint32_t r) const;
  void stream_out(std::uint32_t r);
  void emit(const std::vector<std::pair<std::uint64_t, std::uint32_t>>& order);
  Vec3 centre(std::uint32_t t) const;
  std::uint64_t morton_of(const Vec3& p) const;
  void compact() { compact_corner_mesh(s_.w, {&s_.owner, &s_.frontier, &s_.out_id}, s_.w_of_v0, s_.w_of_t0); }
  void checkpoint(std::uint32_t regions, const StreamedReplayCheckpoints& checkpoints);
  std::size_t bytes_in_memory() const;
  void note_peaks();
  Region bounded(Region r) const;

  CornerMesh& m0_;
  const MergeGraphReader& graph_;
  const std::filesystem::path merges_path_;
  const std::uint64_t leaves_;
  const Vec3 origin_;
  const InputIndexOf input_index_;
  StagedMeshWriter& out_;
  const StreamedReplayParams params_;
  const PartRange part_;
  std::vector<std::uint32_t> region_of_, region_start_;  // per reduced vertex; first vertex per region
  std::vector<std::uint8_t> seen_;                       // per reduced vertex
  StreamedState s_;                                      // what a checkpoint saves
  Region walls_;
  VertexSplitter splitter_{s_.w};  // sequential splits (with walls) and the unfolding
  std::vector<std::uint32_t> cell_of_;  // per vertex in memory: its cell in an iteration's parallel round
  Bounds bounds_;
  std::uint64_t deferred_ = 0;  // splits left to the border replay
};

}  // namespace crust::replay
