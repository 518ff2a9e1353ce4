// The tileset of a staged mesh (tileset.hpp), tiles in batches with a checkpoint after each.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <unordered_map>

#include "crust/io/tileset.hpp"
#include "crust/util/binary_archive.hpp"
#include "crust/util/checksum.hpp"
#include "crust/util/error.hpp"
#include "io/mapped_file.hpp"
#include "io/staged_grid.hpp"
#include "io/tile_writer.hpp"

namespace crust {

namespace {

using nlohmann::json;

/// The grid every tile shares, kept beside the tiles while they are written (a resumed
/// writer reads it instead of sorting the vertices again); not part of the tileset.
constexpr const char* kGridFile = "crust-grid.bin";
constexpr char kGridTag[8] = {'c', 'r', 'u', 's', 't', 'T', 'G', '1'};

struct MovedVertex {
  std::uint32_t vertex, unused;
  Vec3 position;
};

template <class Archive, class Grid, class Moved>
void grid_fields(Archive& a, Grid& grid, Moved& moved) {
  a.value(grid.bits);
  a.value(grid.step);
  a.value(grid.unseparated);
  a.array(moved);
  a.finish();
}

WrittenFile save_grid(const std::filesystem::path& dir, const io::StagedGrid& grid) {
  std::vector<MovedVertex> moved;
  for (const auto& [v, p] : grid.moved) moved.push_back({v, 0, p});
  std::sort(moved.begin(), moved.end(), [](const MovedVertex& a, const MovedVertex& b) { return a.vertex < b.vertex; });
  {
    ArchiveWriter out(dir / kGridFile, kGridTag, "tileset's grid");
    grid_fields(out, grid, moved);
  }
  return {kGridFile, std::filesystem::file_size(dir / kGridFile), file_checksum(dir / kGridFile)};
}

io::StagedGrid load_grid(const std::filesystem::path& dir) {
  io::StagedGrid grid;
  std::vector<MovedVertex> moved;
  ArchiveReader in(dir / kGridFile, kGridTag);
  grid_fields(in, grid, moved);
  for (const MovedVertex& m : moved) grid.moved.emplace(m.vertex, m.position);
  return grid;
}

json file_json(const WrittenFile& f) { return {{"name", f.name}, {"size", f.size}, {"checksum", f.checksum}}; }
WrittenFile file_of(const json& j) {
  return {j.at("name").get<std::string>(), j.at("size").get<std::uint64_t>(), j.at("checksum").get<std::uint64_t>()};
}

json tile_json(std::size_t i, const TileEntry& e, std::uint64_t bytes, const std::array<WrittenFile, 2>& files) {
  return {{"i", i},         {"glb", e.glb},     {"drc", e.drc},     {"corner", {e.corner.x, e.corner.y, e.corner.z}},
          {"high", e.high}, {"vertices", e.vertices}, {"faces", e.faces}, {"bytes", bytes},
          {"files", {file_json(files[0]), file_json(files[1])}}};
}

/// Faces [begin, end) of the staged mesh as a mesh of their own (the moved vertices moved).
Mesh staged_run(const StagedVertex* vertices, const StagedFace* faces, const StagedMesh& staged, std::size_t begin,
                std::size_t end, const io::StagedGrid& grid) {
  Mesh mesh;
  std::unordered_map<std::uint32_t, PointId> local;
  for (std::size_t f = begin; f < end; ++f) {
    Triangle t{};
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = faces[f].v[k];
      if (v >= staged.vertex_count) throw input_error(staged.faces.string(), "a staged triangle names a missing vertex");
      const auto [it, fresh] = local.emplace(v, static_cast<PointId>(mesh.vertices.size()));
      if (fresh) {
        const auto moved = grid.moved.find(v);
        mesh.vertices.push_back(moved != grid.moved.end() ? moved->second : Vec3{vertices[v].x, vertices[v].y, vertices[v].z});
      }
      t[k] = it->second;
    }
    mesh.triangles.push_back(t);
  }
  return mesh;
}

}  // namespace

TilesetStats write_staged_tileset(const std::filesystem::path& dir, const StagedMesh& staged, const OutputParams& params,
                                  std::size_t memory, const TilesetCheckpoints& checkpoints, const TileEncoder& encoder) {
  io::create_tileset_directory(dir);
  const io::MappedFile vmap(staged.vertices), fmap(staged.faces);
  if (vmap.size() < staged.vertex_count * sizeof(StagedVertex) || fmap.size() < staged.face_count * sizeof(StagedFace))
    throw input_error(staged.vertices.string(), "the staged mesh files are truncated");
  const auto* vertices = static_cast<const StagedVertex*>(vmap.data());
  const auto* faces = static_cast<const StagedFace*>(fmap.data());
  const bool resuming = checkpoints.resume_from != nullptr;
  const io::StagedGrid grid =
      resuming ? load_grid(dir) : io::staged_grid(vertices, staged, params.draco_position_bits, dir, memory);
  json done = resuming ? *checkpoints.resume_from : json{{"tiles", json::array()}};
  std::vector<WrittenFile> files;
  if (checkpoints.batch_done) files.push_back(resuming ? file_of(done.at("grid")) : save_grid(dir, grid));
  done["grid"] = file_json(files.empty() ? WrittenFile{} : files.front());
  const std::size_t per_tile = std::max<std::size_t>(1, params.tile_max_faces);
  const std::size_t count = (staged.face_count + per_tile - 1) / per_tile;
  std::vector<TileEntry> tiles(count);
  std::vector<std::uint64_t> bytes(count, 0);
  std::vector<char> kept(count, 0);
  for (const json& t : done["tiles"]) {  // a checkpoint's tiles
    const std::size_t i = t.at("i").get<std::size_t>();
    if (i >= count) throw input_error((dir / kGridFile).string(), "a checkpoint of another tileset");
    const auto corner = t.at("corner").get<std::array<double, 3>>();
    tiles[i] = {t.at("glb").get<std::string>(), t.at("drc").get<std::string>(), {corner[0], corner[1], corner[2]},
                t.at("high").get<std::array<double, 3>>(), t.at("vertices").get<std::size_t>(),
                t.at("faces").get<std::size_t>()};
    bytes[i] = t.at("bytes").get<std::uint64_t>();
    kept[i] = 1;
    for (const json& f : t.at("files")) files.push_back(file_of(f));
  }
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < count; ++i)
    if (!kept[i]) todo.push_back(i);
  // The faces come in the streamed replay's order (regions along a Morton curve, each in
  // Morton order of the triangle centres): consecutive runs are compact tiles.
  if (resuming) spdlog::info("tiles: continuing with {} of {} tiles written", count - todo.size(), count);
  const auto mesh_of = [&](std::size_t i) {
    const std::size_t begin = i * per_tile, end = std::min<std::size_t>(staged.face_count, begin + per_tile);
    return staged_run(vertices, faces, staged, begin, end, grid);
  };
  io::TileBatchDone batch_done;
  if (checkpoints.batch_done) {
    batch_done = [&](std::span<const std::size_t> now, const std::vector<std::array<WrittenFile, 2>>& written) {
      for (std::size_t k = 0; k < now.size(); ++k) {
        done["tiles"].push_back(tile_json(now[k], tiles[now[k]], bytes[now[k]], written[k]));
        files.insert(files.end(), written[k].begin(), written[k].end());
      }
      checkpoints.batch_done(done, files);
    };
  }
  io::write_tiles(dir, todo, mesh_of, grid.step, params, encoder, tiles, bytes, batch_done);
  std::error_code ec;
  std::filesystem::remove(dir / kGridFile, ec);
  TilesetStats stats = io::finish_tileset(dir, tiles, bytes, staged.bounds, grid.step);
  stats.moved_vertices = grid.moved.size();
  return stats;
}

}  // namespace crust
