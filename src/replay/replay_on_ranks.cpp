// The streamed replay in parts over the ranks of an MPI job (issue 19): one part per rank, at
// once, then the border replay on rank 0 (border_replay.hpp). Rank 0 sends every other rank
// the reduced mesh's table and its share of the merge graph (the subtrees of its regions'
// vertices, with their leaves' input indices), which the rank keeps as sparse copies of
// nodes.bin and merges.bin in its own work directory; each rank writes its part's staged
// mesh there, and keeps it (StagedOnRanks); rank 0 takes the parts' remainders back in rank
// order and writes the border replay's records, numbered after every part's vertices. When
// rank 0 writes the output, gather_on_root then brings it the parts' staged meshes: the whole
// staged mesh as replay_streamed_in_parts writes it in one process.
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <spdlog/spdlog.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "crust/dist/collectives.hpp"
#include "crust/replay/streamed_replay.hpp"
#include "crust/util/clock.hpp"
#include "crust/util/error.hpp"
#include "crust/util/memory.hpp"
#include "io/mapped_file.hpp"
#include "replay/border_replay.hpp"

namespace crust {

namespace {

namespace fs = std::filesystem;

/// What every rank learns first.
struct Header {
  std::uint64_t leaves = 0, node_count = 0;
  double origin[3] = {0, 0, 0};
  StreamedReplayParams params;
};

/// A node of a rank's share: its merge (a = kNone for a leaf), position and weight, and for
/// a leaf its input index.
struct NodeRecord {
  std::uint64_t node, a, b, input_index;
  GraphNode g;
};

constexpr std::uint64_t kNone = ~std::uint64_t{0};

constexpr std::size_t kRecordsPerMessage = std::size_t{1} << 20;

/// The subtrees of the reduced vertices [lo, hi) of `m0` as records.
std::vector<NodeRecord> subtrees(const replay::CornerMesh& m0, std::uint32_t lo, std::uint32_t hi,
                                 const MergeGraphReader& graph, const DiskGrid& grid, const fs::path& merges_path) {
  std::vector<NodeRecord> records;
  std::vector<std::uint64_t> stack;
  const std::uint64_t leaves = graph.leaves();
  for (std::uint32_t u = lo; u < hi; ++u) {
    if (m0.node[u] == replay::kNoNode) continue;
    stack.push_back(m0.node[u].value);
    while (!stack.empty()) {
      const std::uint64_t n = stack.back();
      stack.pop_back();
      NodeRecord r{n, kNone, kNone, kNone, m0.nodes[n]};
      if (n >= leaves) {
        const std::optional<Merge> m = graph.merge_of(n);
        if (!m) throw input_error(merges_path.string(), "node " + std::to_string(n) + " has no merge");
        r.a = m->a, r.b = m->b;
        stack.push_back(m->a);
        stack.push_back(m->b);
      } else {
        r.input_index = grid.record(n).index;
      }
      records.push_back(r);
    }
  }
  return records;
}

/// Rank 0: the subtrees of the vertices of rank `to`'s regions, to it in messages; walked in
/// parallel, a batch of reduced vertices per task, the batches sent in order.
void send_share(int to, const replay::CornerMesh& m0, const std::vector<std::uint32_t>& starts,
                const std::vector<std::uint32_t>& cuts, const MergeGraphReader& graph, const DiskGrid& grid,
                const fs::path& merges_path) {
  constexpr std::uint32_t kRootsPerTask = 4096, kTasksAtOnce = 64;
  const std::uint32_t lo = starts[cuts[to]], hi = starts[cuts[to + 1]];
  std::vector<NodeRecord> message;
  double walk = 0, send = 0;
  std::uint64_t nodes = 0;
  const auto send_message = [&] {
    const auto t = std::chrono::steady_clock::now();
    dist::send_to(to, dist::bytes_of(message));
    send += seconds_since(t);
    nodes += message.size();
    message.clear();
  };
  for (std::uint32_t first = lo; first < hi; first += kRootsPerTask * kTasksAtOnce) {
    const auto t = std::chrono::steady_clock::now();
    const std::uint32_t tasks = std::min<std::uint32_t>(kTasksAtOnce, (hi - first + kRootsPerTask - 1) / kRootsPerTask);
    std::vector<std::vector<NodeRecord>> walked(tasks);
    tbb::parallel_for(std::uint32_t{0}, tasks, [&](std::uint32_t i) {
      const std::uint32_t a = first + i * kRootsPerTask, b = std::min(hi, a + kRootsPerTask);
      walked[i] = subtrees(m0, a, b, graph, grid, merges_path);
    });
    walk += seconds_since(t);
    for (const std::vector<NodeRecord>& w : walked) {
      message.insert(message.end(), w.begin(), w.end());
      if (message.size() >= kRecordsPerMessage) send_message();
    }
  }
  if (!message.empty()) send_message();
  dist::send_to(to, std::string());  // the end
  spdlog::info("replay over the ranks: rank {}'s share, {} nodes: walked in {:.2f} s, sent in {:.2f} s", to, nodes, walk,
               send);
}

/// Another rank: its share into sparse copies of nodes.bin, merges.bin and the leaves'
/// input indices in `dir`.
struct Share {
  io::MappedFile nodes, input_index;
  fs::path merges;
};
Share receive_share(const fs::path& dir, const Header& h, const replay::CornerMesh& m0,
                    const std::vector<GraphNode>& reduced_nodes, const std::vector<std::uint64_t>& counts) {
  Share s{io::MappedFile::writable(dir / "nodes.bin", h.node_count * sizeof(GraphNode)),
          io::MappedFile::writable(dir / "input_index.bin", h.leaves * sizeof(std::uint64_t)), dir / "merges.bin"};
  auto* nodes = static_cast<GraphNode*>(s.nodes.data());
  auto* index = static_cast<std::uint64_t*>(s.input_index.data());
  for (std::size_t u = 0; u < m0.vertices(); ++u)
    if (m0.node[u] != replay::kNoNode) nodes[m0.node[u].value] = reduced_nodes[u];
  SparseMergeGraph merges(s.merges, h.leaves, counts);
  for (;;) {
    const std::string bytes = dist::receive_from_root();
    if (bytes.empty()) break;
    std::vector<NodeRecord> records;
    dist::append_items(bytes, records);
    for (const NodeRecord& r : records)
      if (r.node >= h.node_count) throw input_error(s.merges.string(), "a node beyond the merge graph");
    // Into the mapped copies in parallel: every record has a place of its own.
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, records.size(), 4096), [&](const auto& range) {
      for (std::size_t i = range.begin(); i < range.end(); ++i) {
        const NodeRecord& r = records[i];
        nodes[r.node] = r.g;
        if (r.a != kNone) merges.set({r.node, r.a, r.b});
        else if (r.node < h.leaves) index[r.node] = r.input_index;
      }
    });
  }
  return s;
}

/// Every rank's file `mine` (`bytes` long) onto rank 0 in pieces: rank r's into `into[r]`
/// (r > 0; rank 0's stays where it is).
void gather_file(const fs::path& mine, std::uint64_t bytes, const std::vector<fs::path>& into) {
  io::MappedFile map;
  if (bytes > 0 && dist::ranks().rank != 0) map = io::MappedFile(mine);
  std::vector<std::ofstream> out(into.size());
  for (std::size_t r = 1; r < into.size(); ++r) out[r].open(into[r], std::ios::binary | std::ios::trunc);
  dist::pieces_to_root(
      dist::ranks().rank == 0 ? 0 : bytes,
      [&](std::uint64_t at, std::uint64_t size) { return std::string(static_cast<const char*>(map.data()) + at, size); },
      [&](int rank, std::uint64_t, std::string_view b) { out[static_cast<std::size_t>(rank)].write(b.data(), static_cast<std::streamsize>(b.size())); });
  for (std::size_t r = 1; r < into.size(); ++r)
    if (!out[r].flush()) throw resource_error(into[r].string() + ": cannot write a rank's part of the replay");
}

/// What every rank holds of the replay: the reduced mesh's table (rank 0's setup, a copy on
/// the others), the iteration counts and the regions' cuts into parts.
struct Common {
  std::optional<replay::StreamedSetup> setup;  // rank 0
  replay::CornerMesh copy;                     // the other ranks' table
  Header h;
  std::vector<std::uint64_t> counts;  // merges per iteration
  std::vector<GraphNode> reduced_nodes;
  std::vector<std::uint32_t> starts, cuts;
  replay::CornerMesh& m0() { return setup ? setup->table.m : copy; }
};

/// Rank 0's table, counts and cuts on every rank.
void share_table(Common& c, const Mesh* reduced, const DecimationResult* decimation, const DiskGrid* grid,
                 const StreamedReplayParams& params, const std::vector<std::uint64_t>* left_out) {
  if (dist::ranks().rank == 0) {
    c.setup.emplace(*reduced, *decimation, left_out);
    c.h.leaves = decimation->leaves;
    c.h.node_count = c.setup->node_map.size() / sizeof(GraphNode);
    const Vec3 o = grid->origin();
    c.h.origin[0] = o.x, c.h.origin[1] = o.y, c.h.origin[2] = o.z;
    c.h.params = params;
    for (std::size_t it = 0; it < c.setup->graph.iterations(); ++it) c.counts.push_back(c.setup->graph.merges(it));
    const replay::CornerMesh& m = c.setup->table.m;
    for (std::size_t u = 0; u < m.vertices(); ++u)
      c.reduced_nodes.push_back(m.node[u] == replay::kNoNode ? GraphNode{} : m.nodes[m.node[u].value]);
    std::vector<std::uint32_t> region_of;
    c.starts = replay::region_starts(m, params.region_points, region_of);
    c.cuts = replay::part_cuts(m, c.starts, static_cast<std::uint32_t>(dist::ranks().size));
  }
  dist::broadcast_value(c.h);
  replay::CornerMesh& m0 = c.m0();
  dist::broadcast_items(m0.node);
  dist::broadcast_items(m0.vertex_corner);
  dist::broadcast_items(m0.vertex);
  dist::broadcast_items(m0.opposite);
  dist::broadcast_items(c.counts);
  dist::broadcast_items(c.reduced_nodes);
  dist::broadcast_items(c.starts);
  dist::broadcast_items(c.cuts);
}

/// What rank 0 takes of the parts for the border replay: their vertex counts, remainders
/// and totals.
struct Parts {
  std::vector<std::uint64_t> vertices;
  std::vector<replay::Remainder> remainders;
  std::vector<replay::RunTotals> totals;
};
Parts gather_parts(const replay::PartResult& part, const fs::path& workdir) {
  const bool root = dist::ranks().rank == 0;
  const int size = root ? dist::ranks().size : 0;
  Parts g;
  g.vertices = dist::gather_values_to_root(part.staged.vertex_count);
  g.remainders.resize(size);
  const fs::path mine = workdir / "remainder.bin";
  std::string bytes;
  if (!root) {
    replay::save_remainder(mine, part.remainder);
    const io::MappedFile map(mine);
    bytes.assign(static_cast<const char*>(map.data()), map.size());
  }
  dist::stream_to_root(bytes, [&](int r, std::string_view b) {
    if (r == 0) return;
    const fs::path file = workdir / ("rank" + std::to_string(r) + "_remainder.bin");
    std::ofstream(file, std::ios::binary).write(b.data(), static_cast<std::streamsize>(b.size()));
    g.remainders[r] = replay::load_remainder(file);
    fs::remove(file);
  });
  g.totals = dist::gather_values_to_root(part.totals);
  return g;
}

/// Rank 0: the border replay after the parts' `offsets` into `out`, and the figures of the
/// whole mesh: what `out` holds after `before_vertices` and `before_faces` in other files.
/// Returns what `out` holds.
StagedMesh border_on_root(Common& c, const replay::PartsInput& in, replay::PartResult& part, Parts& g,
                          const std::vector<std::uint64_t>& offsets, StagedMeshWriter& out,
                          const DecimationResult& decimation, const std::vector<std::uint64_t>* left_out,
                          ReplayStats* stats_out, StreamedReplayStats* streamed, StreamedReplayStats& timing,
                          std::uint64_t before_vertices, std::uint64_t before_faces) {
  g.remainders[0] = std::move(part.remainder);
  replay::RunTotals sum;
  for (const replay::RunTotals& totals : g.totals) sum += totals;
  const auto t = std::chrono::steady_clock::now();
  const auto regions = static_cast<std::uint32_t>(c.starts.size() - 1);
  const replay::RunTotals border = replay::replay_border(in, regions, g.remainders, offsets, out);
  timing.border_seconds = seconds_since(t);
  sum += border;
  const StagedMesh written = out.finish();
  StagedMesh whole = written;
  whole.vertex_count += before_vertices, whole.face_count += before_faces;
  replay::report_replay(whole, *c.setup, sum, decimation, left_out, stats_out);
  if (streamed) {
    replay::record_parts(timing, regions, static_cast<std::uint64_t>(dist::ranks().size), sum, border);
    *streamed = std::move(timing);
  }
  return written;
}

/// Every rank: its part's place in the whole mesh; rank 0 writes the border replay's records
/// into `workdir`, numbered after every part's vertices.
void keep_on_ranks(Common& c, const replay::PartsInput& in, replay::PartResult& part, Parts& g, const fs::path& workdir,
                   const DecimationResult* decimation, const std::vector<std::uint64_t>* left_out,
                   ReplayStats* stats_out, StreamedReplayStats* streamed, StreamedReplayStats& timing,
                   StagedOnRanks& kept) {
  kept = {};
  kept.part = part.staged;
  kept.first_vertex = dist::sum_before(part.staged.vertex_count);
  kept.first_face = dist::sum_before(part.staged.face_count);
  std::array<std::uint64_t, 3> whole{part.staged.vertex_count, part.staged.face_count, part.staged.wide_index ? 1u : 0u};
  dist::sum_over_ranks(whole);
  if (dist::ranks().rank == 0) {
    std::vector<std::uint64_t> offsets{0};
    for (const std::uint64_t n : g.vertices) offsets.push_back(offsets.back() + n);
    StagedMeshWriter out(workdir / "border_vertices.bin", workdir / "border_faces.bin", nullptr, whole[0]);
    kept.border = border_on_root(c, in, part, g, offsets, out, *decimation, left_out, stats_out, streamed, timing,
                                 whole[0], whole[1]);
  }
  std::array<std::uint64_t, 3> border{kept.border.vertex_count, kept.border.face_count, kept.border.wide_index ? 1u : 0u};
  dist::broadcast_value(border);
  kept.vertices = whole[0] + border[0];
  kept.faces = whole[1] + border[1];
  kept.wide_index = whole[2] + border[2] > 0;
}

}  // namespace

void replay_on_ranks(const Mesh* reduced, const DecimationResult* decimation, const DiskGrid* grid,
                     const fs::path& workdir, const StreamedReplayParams& params, StagedOnRanks& kept,
                     ReplayStats* stats_out, StreamedReplayStats* streamed, const std::vector<std::uint64_t>* left_out,
                     std::vector<RankFigures>* ranks) {
  const dist::CollectivePhase phase;
  const auto t0 = std::chrono::steady_clock::now();
  const PrivateMemorySampler memory(20);
  const std::uint64_t sent_before = dist::bytes_sent();
  const int rank = dist::ranks().rank, size = dist::ranks().size;
  Common c;
  share_table(c, reduced, decimation, grid, params, left_out);
  replay::CornerMesh& m0 = c.m0();
  // Every other rank's share of the merge graph.
  Share share;
  std::optional<MergeGraphReader> graph_copy;
  StreamedReplayStats timing;
  auto t = std::chrono::steady_clock::now();
  if (rank == 0) {
    for (int to = 1; to < size; ++to) send_share(to, m0, c.starts, c.cuts, c.setup->graph, *grid, decimation->merges);
    timing.share_seconds = seconds_since(t);
  } else {
    share = receive_share(workdir, c.h, m0, c.reduced_nodes, c.counts);
    if (const char* pause = std::getenv("CRUST_DEBUG_PAUSE_IN_REPLAY_MS"))  // test hook: a rank killed in the replay
      std::this_thread::sleep_for(std::chrono::milliseconds(std::atoi(pause)));
    m0.nodes = static_cast<const GraphNode*>(share.nodes.data());
    graph_copy.emplace(share.merges);
  }
  const auto* copied_index = static_cast<const std::uint64_t*>(share.input_index.data());
  const replay::PartsInput in{m0, rank == 0 ? c.setup->graph : *graph_copy, rank == 0 ? decimation->merges : share.merges,
                              c.h.leaves, Vec3{c.h.origin[0], c.h.origin[1], c.h.origin[2]},
                              [grid, copied_index](std::uint64_t leaf) {
                                return grid ? grid->record(leaf).index : copied_index[leaf];
                              },
                              c.h.params};
  const auto p = static_cast<std::uint32_t>(rank);
  t = std::chrono::steady_clock::now();
  replay::PartResult part = replay::replay_part(in, c.cuts, p, workdir / "part_vertices.bin", workdir / "part_faces.bin");
  const double part_seconds = seconds_since(t);
  spdlog::info("replay over {} ranks: this rank's part, regions {} to {} of {}: {} vertices, {} splits left to the "
               "border, in {:.2f} s", size, c.cuts[p], c.cuts[p + 1], c.starts.size() - 1, part.staged.vertex_count,
               part.totals.deferred, part_seconds);
  t = std::chrono::steady_clock::now();
  timing.part_seconds = dist::gather_values_to_root(part_seconds);
  Parts g = gather_parts(part, workdir);
  timing.gather_seconds = seconds_since(t);
  RankFigures figures{part.staged.vertex_count, 0, 0, 0};
  figures.seconds = seconds_since(t0);
  figures.peak_private_bytes = memory.peak();
  figures.bytes_sent = dist::bytes_sent() - sent_before;
  const std::vector<RankFigures> all_figures = dist::gather_values_to_root(figures);
  if (ranks && rank == 0) *ranks = all_figures;
  keep_on_ranks(c, in, part, g, workdir, decimation, left_out, stats_out, streamed, timing, kept);
}

StagedMesh gather_on_root(const StagedOnRanks& kept, const fs::path& workdir, const fs::path& vertices_file,
                          const fs::path& faces_file, double* gather_seconds, double* concatenate_seconds) {
  const dist::CollectivePhase phase;
  auto t = std::chrono::steady_clock::now();
  const bool root = dist::ranks().rank == 0;
  const int size = root ? dist::ranks().size : 0;
  std::vector<fs::path> vertex_files(size), face_files(size);
  for (int r = 1; r < size; ++r) {
    vertex_files[r] = workdir / ("rank" + std::to_string(r) + "_vertices.bin");
    face_files[r] = workdir / ("rank" + std::to_string(r) + "_faces.bin");
  }
  const std::vector<std::uint64_t> faces = dist::gather_values_to_root(kept.part.face_count);
  gather_file(kept.part.vertices, kept.part.vertex_count * sizeof(StagedVertex), vertex_files);
  gather_file(kept.part.faces, kept.part.face_count * sizeof(StagedFace), face_files);
  const std::vector<std::uint64_t> vertices = dist::gather_values_to_root(kept.part.vertex_count);
  if (gather_seconds) *gather_seconds = seconds_since(t);
  if (!root) return {};
  t = std::chrono::steady_clock::now();
  StagedMeshWriter out(vertices_file, faces_file);
  for (int r = 0; r < dist::ranks().size; ++r) {
    const auto at = static_cast<std::size_t>(r);
    const StagedMesh part = r == 0 ? kept.part : StagedMesh{vertex_files[at], face_files[at], vertices[at], faces[at], {}, false};
    append_staged_mesh(out, part);
    fs::remove(part.vertices);
    fs::remove(part.faces);
  }
  append_staged_mesh(out, kept.border, true);  // numbered after the parts' vertices already
  fs::remove(kept.border.vertices);
  fs::remove(kept.border.faces);
  StagedMesh staged = out.finish();
  if (concatenate_seconds) *concatenate_seconds = seconds_since(t);
  return staged;
}

}  // namespace crust
