// The streamed replay's output (streamed_run.hpp): the finished triangles written to the
// staged mesh and dropped from memory, and the checkpoints between regions.
#include <algorithm>
#include <functional>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include "crust/util/error.hpp"
#include "replay/split_geometry.hpp"
#include "replay/streamed_run.hpp"

namespace crust::replay {

namespace {

/// Rings of triangles kept in memory around the vertices of unfinished regions: the splits
/// there and the unfolding after them reach about that far.
constexpr std::uint8_t kKeptRings = 3;

}  // namespace

/// Whether vertex v's triangles may still change after region r: its region comes later; in
/// a part, it belongs to another part or its split was deferred (it is still merged).
bool StreamedReplay::unfinished(std::uint32_t v, std::uint32_t r) const {
  if (s_.owner[v] > r) return true;
  return part_.defer && (barred(v) || (s_.w.node[v] != kNoNode && s_.w.node[v].value >= leaves_));
}

/// Writes and drops the triangles further than kKeptRings rings from every unfinished
/// vertex (all of them after the last region).
void StreamedReplay::stream_out(std::uint32_t r) {
  const std::size_t nv = s_.w.vertices(), nt = s_.w.triangles();
  std::vector<std::uint8_t> near(nv, 0);  // 1: unfinished, 2: a ring from one, ...
  tbb::parallel_for(std::size_t{0}, nv,
                    [&](std::size_t v) { near[v] = unfinished(static_cast<std::uint32_t>(v), r) ? 1 : 0; });
  mark_rings(s_.w, near, kKeptRings);
  std::vector<std::uint32_t> finished;
  for (std::uint32_t t = 0; t < nt; ++t) {
    if (s_.w.hole(t)) continue;
    const std::uint32_t* tv = &s_.w.vertex[3 * t];
    if (near[tv[0]] == 0 && near[tv[1]] == 0 && near[tv[2]] == 0) finished.push_back(t);
  }
  // In Morton order of their centres: consecutive triangles of the output are neighbours.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> order(finished.size());
  tbb::parallel_for(std::size_t{0}, finished.size(),
                    [&](std::size_t i) { order[i] = {morton_of(centre(finished[i])), finished[i]}; });
  tbb::parallel_sort(order.begin(), order.end());
  s_.folds += tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, order.size()), std::uint64_t{0},
      [&](const auto& range, std::uint64_t n) {
        for (std::size_t i = range.begin(); i < range.end(); ++i) n += detail::folded(s_.w, order[i].second) ? 1 : 0;
        return n;
      },
      std::plus<>());
  emit(order);
  for (const std::uint32_t t : finished) s_.w.vertex[3 * t] = kNoVertex;  // a hole now
  for (const std::uint32_t t : finished) {
    for (std::uint32_t c = 3 * t; c < 3 * t + 3; ++c) {
      const std::uint32_t o = s_.w.opposite[c];
      if (o == kNoCorner || s_.w.hole(o / 3)) continue;
      s_.w.opposite[o] = kNoCorner;  // a frontier edge of what stays
      ++s_.frontier[s_.w.vertex[CornerMesh::next(o)]], ++s_.frontier[s_.w.vertex[CornerMesh::prev(o)]];
    }
  }
}

/// Writes the triangles (in this order) and, before, each vertex the first time one uses it.
void StreamedReplay::emit(const std::vector<std::pair<std::uint64_t, std::uint32_t>>& order) {
  std::vector<std::uint32_t> fresh;
  std::vector<StagedFace> faces(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = s_.w.vertex[3 * order[i].second + k];
      if (s_.out_id[v] == kNoVertex) {
        if (out_.vertices() + fresh.size() >= kNoVertex)
          throw resource_error("the streamed replay: too many vertices for 32-bit numbers");
        s_.out_id[v] = static_cast<std::uint32_t>(out_.vertices() + fresh.size());
        fresh.push_back(v);
      }
      faces[i].v[k] = s_.out_id[v];
    }
  }
  std::vector<StagedVertex> records(fresh.size());
  tbb::parallel_for(std::size_t{0}, fresh.size(), [&](std::size_t i) {
    const Vec3 p = origin_ + s_.w.pos(fresh[i]);
    const std::uint64_t node = s_.w.node[fresh[i]].value;
    records[i] = {p.x, p.y, p.z, node < leaves_ ? input_index_(node) : kNoInputIndex};
  });
  for (const StagedVertex& v : records) {
    s_.leaf_vertices += v.input_index != kNoInputIndex ? 1 : 0;
    out_.vertex(v);
  }
  for (const StagedFace& f : faces) out_.face(f);
}

Vec3 StreamedReplay::centre(std::uint32_t t) const {
  return (s_.w.pos(s_.w.vertex[3 * t]) + s_.w.pos(s_.w.vertex[3 * t + 1]) + s_.w.pos(s_.w.vertex[3 * t + 2])) / 3.0;
}

/// The state after `regions` regions into one of the two state files (the other keeps the
/// previous checkpoint's), the staged files flushed, then the caller's record of it.
void StreamedReplay::checkpoint(std::uint32_t regions, const StreamedReplayCheckpoints& checkpoints) {
  out_.flush();
  s_.regions_done = regions;
  s_.splitter_stats = splitter_.stats();
  s_.staged = out_.so_far();
  const std::filesystem::path& file = checkpoints.state_files[regions % 2];
  save_streamed_state(file, s_);
  checkpoints.region_done(regions, file);
}

}  // namespace crust::replay
