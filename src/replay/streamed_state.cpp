// The streamed replay's state file (streamed_state.hpp), a binary archive of its fields.
#include "replay/streamed_state.hpp"

#include <string>

#include <spdlog/spdlog.h>

#include "crust/util/binary_archive.hpp"
#include "crust/util/error.hpp"

namespace crust::replay {

namespace {

constexpr char kTag[8] = {'c', 'r', 'u', 's', 't', 'R', 'S', '1'};

/// Every field in order, for writing (a const state) or reading.
template <class Archive, class State>
void fields(Archive& a, State& s) {
  a.value(s.regions_done);
  a.array(s.w.node);
  a.array(s.w.vertex_corner);
  a.array(s.w.vertex);
  a.array(s.w.opposite);
  a.array(s.owner);
  a.array(s.frontier);
  a.array(s.out_id);
  a.array(s.w_of_v0);
  a.array(s.w_of_t0);
  a.array(s.loaded);
  a.value(s.cell_stats);
  a.value(s.splitter_stats);
  for (auto* counter : {&s.walled, &s.retried, &s.folds, &s.leaf_vertices, &s.peak_vertices, &s.peak_triangles,
                        &s.peak_bytes})
    a.value(*counter);
  a.value(s.staged.vertex_count);
  a.value(s.staged.face_count);
  a.value(s.staged.bounds);
  a.value(s.staged.wide_index);
  a.finish();
}

}  // namespace

void save_streamed_state(const std::filesystem::path& path, const StreamedState& s) {
  const std::filesystem::path temp = path.string() + ".tmp";
  {
    ArchiveWriter out(temp, kTag, "replay's checkpoint");
    fields(out, s);
  }
  std::error_code ec;
  std::filesystem::rename(temp, path, ec);
  if (ec) throw resource_error(path.string() + ": cannot write the replay's checkpoint (" + ec.message() + ")");
}

void load_streamed_state(const std::filesystem::path& path, StreamedState& s, std::size_t reduced_vertices,
                         std::size_t reduced_triangles) {
  ArchiveReader in(path, kTag);
  fields(in, s);
  const std::size_t nv = s.w.node.size(), nc = s.w.vertex.size();
  if (s.w.vertex_corner.size() != nv || s.owner.size() != nv || s.frontier.size() != nv || s.out_id.size() != nv ||
      s.w.opposite.size() != nc || nc % 3 != 0)
    in.fail("a replay checkpoint with arrays of unequal lengths");
  if (s.w_of_v0.size() != reduced_vertices || s.w_of_t0.size() != reduced_triangles ||
      s.loaded.size() != reduced_triangles)
    in.fail("a replay checkpoint of another reduced mesh");
  spdlog::info("replay: continuing after region {} ({} vertices and {} triangles staged)", s.regions_done,
               s.staged.vertex_count, s.staged.face_count);
}

}  // namespace crust::replay
