#include "crust/decimate/decimation.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include <spdlog/spdlog.h>

#include "crust/grid/brick_iteration.hpp"
#include "crust/util/error.hpp"
#include "crust/util/memory.hpp"
#include "crust/decimate/merge_graph.hpp"
#include "crust/io/point_stream.hpp"
#include "decimate/level_steps.hpp"
#include "grid/level_file.hpp"
#include "io/mapped_file.hpp"
#include "io/positioned_file.hpp"

namespace crust {

namespace {

namespace fs = std::filesystem;

using grid::LevelPoint;
using grid::level_scan;
using namespace decimation;

/// What one brick contributes to the next level: its points in record order, each unpaired
/// record carried over and each pair's parent in the place of its lower record, so that a
/// level's order does not depend on how the records were cut into bricks (nor on the threads,
/// nor on the ranks of an MPI job: distributed_decimation.cpp emits the same sequence).
struct BrickOutput {
  NeighbourDistanceSum nn_distance_sum;  // of the brick's points to their nearest neighbours
  std::vector<LevelPoint> points;   // a parent's index is filled in later, in brick order
  std::vector<std::uint32_t> parent_slot;  // the place in `points` of each merge's parent
  std::vector<Merge> merges;         // parent filled in later, in brick order
  std::vector<GraphNode> parents;    // their nodes (relative to the first grid's origin)
};

/// Mutually nearest pairs among the brick's records: a pair is emitted by its lower record.
/// `first_level`: the records of the first grid carry file indices; their nodes are the
/// record numbers. Later levels' records carry their node.
BrickOutput decimate_brick(const DiskGrid& g, const GridBrick& b, const GraphNode* nodes, const Vec3& origin0,
                           bool first_level) {
  const auto node_of = [&](std::size_t r) { return first_level ? std::uint64_t{r} : g.record(r).index; };
  BrickOutput out;
  std::vector<std::size_t> nn(b.size());
  for (std::size_t r = b.first; r < b.last; ++r) {
    nn[r - b.first] = nearest_other(g, r);
    if (nn[r - b.first] != kNoNeighbour) {
      out.nn_distance_sum.add(norm(g.position(g.record(r)) - g.position(g.record(nn[r - b.first]))), g.cell_size());
    }
  }
  for (std::size_t r = b.first; r < b.last; ++r) {
    const std::size_t s = nn[r - b.first];
    const GridRecord& rec = g.record(r);
    const std::uint64_t a = node_of(r);
    bool mutual = false;
    if (s != kNoNeighbour) {
      const std::size_t t = s >= b.first && s < b.last ? nn[s - b.first] : nearest_other(g, s);
      mutual = t == r;
    }
    if (!mutual) {
      const Vec3 p = g.position(rec);
      out.points.push_back({p.x, p.y, p.z, a});
      continue;
    }
    if (s < r) continue;  // emitted with s
    const std::uint64_t b_node = node_of(s);
    const PairMerge m = merge_pair(g.position(rec), nodes[a].weight, g.position(g.record(s)), nodes[b_node].weight, origin0);
    out.parent_slot.push_back(static_cast<std::uint32_t>(out.points.size()));
    out.points.push_back({m.position.x, m.position.y, m.position.z, 0});
    out.merges.push_back({0, a, b_node});
    out.parents.push_back(m.node);
  }
  return out;
}

/// One iteration's outputs, appended in brick order: parents numbered from next_id, merges
/// and nodes appended to the graph, the next level's points written.
struct LevelWriter {
  MergeGraphWriter& graph;
  const io::PositionedFile& nodes;
  const io::PositionedFile& next_points;
  std::uint64_t next_id;
  std::uint64_t written = 0;
  std::uint64_t merged_pairs = 0;
  NeighbourDistanceSum nn_distance_sum{};
  std::vector<Merge> merges{};
  std::vector<GraphNode> parents{};
  std::vector<LevelPoint> points{};

  void append(std::span<BrickOutput> outputs) {
    merges.clear();
    parents.clear();
    points.clear();
    for (BrickOutput& o : outputs) {
      nn_distance_sum.merge(o.nn_distance_sum);
      for (std::size_t m = 0; m < o.merges.size(); ++m) {
        Merge merge = o.merges[m];
        merge.parent = next_id + merges.size();
        merges.push_back(merge);
        parents.push_back(o.parents[m]);
        o.points[o.parent_slot[m]].index = merge.parent;
      }
      points.insert(points.end(), o.points.begin(), o.points.end());
    }
    graph.append(merges);
    nodes.write_at(parents.data(), parents.size() * sizeof(GraphNode), next_id * sizeof(GraphNode));
    next_points.write_at(points.data(), points.size() * sizeof(LevelPoint), written * sizeof(LevelPoint));
    written += points.size();
    next_id += merges.size();
    merged_pairs += merges.size();
  }
};

/// Builds the next level's grid from `level_file` in the other of two level directories
/// (`level_dir` flips), with cells of kLevelCellSpacings times `spacing` (the next level's
/// expected spacing). The previous level's
/// files go with it (`had_level`: `level` held a level of its own, not the first grid).
void build_next_level(const fs::path& workdir, const fs::path& level_file, const GridParams& grid_params,
                      double spacing, bool had_level, std::optional<DiskGrid>& level, int& level_dir) {
  const fs::path dir = workdir / ("level-" + std::to_string(level_dir));
  level_dir ^= 1;
  fresh_level_directory(dir);
  GridParams level_params = grid_params;
  level_params.cell_size = kLevelCellSpacings * spacing;
  const io::MappedFile level_points(level_file);
  DiskGrid next = DiskGrid::build(level_scan(level_points), dir, level_params);
  level.reset();  // the previous level's files go with it
  std::error_code ec;
  if (had_level) fs::remove_all(workdir / ("level-" + std::to_string(level_dir)), ec);
  level.emplace(std::move(next));
}

/// The last level's points in memory, their input_index the position in `nodes`, which gets
/// each one's merge-graph node (the record number when no level was built).
PointCloud reduced_points(const DiskGrid& grid, const DiskGrid& current, std::vector<NodeId>& nodes) {
  PointCloud reduced;
  reduced.positions.reserve(current.size());
  reduced.input_index.reserve(current.size());
  nodes.reserve(current.size());
  for (std::size_t r = 0; r < current.size(); ++r) {
    const GridRecord& rec = current.record(r);
    reduced.positions.push_back(current.position(rec));
    reduced.input_index.push_back(r);
    nodes.push_back(NodeId{&current == &grid ? r : rec.index});
  }
  reduced.points_in_file = grid.size();
  return reduced;
}

}  // namespace

DecimationResult decimate(const DiskGrid& grid, const fs::path& workdir, std::uint64_t target,
                          const DecimateParams& params, const GridParams& grid_params, int threads,
                          const DecimationCheckpoints& checkpoints) {
  DecimationResult result;
  result.leaves = grid.size();
  result.merges = workdir / "merges.bin";
  result.nodes = workdir / "nodes.bin";
  const Vec3 origin0 = grid.origin();
  const std::optional<DecimationLevel>& from = checkpoints.resume_from;
  // Leaf r is record r of the first grid: the records' index field becomes the node id.
  io::PositionedFile nodes = from ? io::PositionedFile(result.nodes, from->next_id * sizeof(GraphNode))
                                  : io::PositionedFile(result.nodes);
  if (!from) write_leaves(grid, nodes);
  MergeGraphWriter graph = from ? MergeGraphWriter::resume(result.merges, from->merges_bytes)
                                : MergeGraphWriter(result.merges, grid.size());
  std::uint64_t next_id = from ? from->next_id : grid.size();

  const std::uint64_t budget = resolve_memory_budget(grid_params.memory_budget);
  std::optional<DiskGrid> level;  // the current level when it is not `grid`
  const DiskGrid* current = &grid;
  int level_dir = 0;
  bool stopped = from && from->stopped;
  if (from) {
    level.emplace(DiskGrid::open(workdir / from->level_directory));
    current = &*level;
    level_dir = from->level_directory == "level-0" ? 1 : 0;  // the next level goes to the other
    result.iterations = from->iterations;
    spdlog::info("decimation: continuing after iteration {} ({} points) from {}", from->iterations, current->size(),
                 (workdir / from->level_directory).string());
  }
  const std::uint64_t before = grid.size();
  while (!stopped && current->size() > target && static_cast<int>(result.iterations) < params.max_iterations) {
    const io::MappedFile node_map(result.nodes);
    const auto* node = static_cast<const GraphNode*>(node_map.data());
    // Level 0's records carry file indices; its node ids are the record numbers.
    const bool first_level = current == &grid;
    const fs::path level_file = workdir / "level.tmp";
    io::PositionedFile next_points(level_file);
    graph.begin_iteration(static_cast<std::uint32_t>(result.iterations));

    // About 80 bytes per point of a brick in flight: neighbours, outputs.
    const BrickPlan plan = plan_bricks(budget / 4, 80, threads);
    LevelWriter writer{graph, nodes, next_points, next_id};
    for_each_brick_in_order<BrickOutput>(
        *current, plan, [&](const GridBrick& b) { return decimate_brick(*current, b, node, origin0, first_level); },
        [&](std::span<BrickOutput> outputs) { writer.append(outputs); });
    next_id = writer.next_id;
    release_free_memory();  // the bricks' outputs, freed in many arenas, before the level's grid
    const std::uint64_t written = writer.written, merged_pairs = writer.merged_pairs;
    graph.end_iteration();
    next_points.close();
    ++result.iterations;
    spdlog::info("decimation iteration {}: {} -> {} points ({} mutually nearest pairs merged)", result.iterations,
                 current->size(), written, merged_pairs);
    build_next_level(workdir, level_file, grid_params,
                     next_level_spacing(writer.nn_distance_sum, current->cell_size(), current->size(), written),
                     current != &grid, level, level_dir);
    std::error_code ec;
    fs::remove(level_file, ec);
    current = &*level;
    stopped = merged_pairs == 0;
    if (checkpoints.level_done) {
      checkpoints.level_done({result.iterations, next_id, graph.bytes(), "level-" + std::to_string(level_dir ^ 1), stopped});
    }
  }
  graph.close();
  nodes.close();
  result.reduced = reduced_points(grid, *current, result.reduced_nodes);
  const std::uint64_t reduced = current->size();  // before the level goes (current may be it)
  if (level) {  // the reduced points are in memory now: the last level's files go
    level.reset();
    std::error_code ec;
    fs::remove_all(workdir / ("level-" + std::to_string(level_dir ^ 1)), ec);
  }
  result.stats = {before, reduced, target, result.iterations, next_id - grid.size()};
  return result;
}

}  // namespace crust
