// The tileset writer and reader (see tileset.hpp). glTF through tinygltf, tileset.json
// through nlohmann::json, the tiles' Draco data through draco_io.cpp.
#include "crust/io/tileset.hpp"

#include <spdlog/spdlog.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <stdexcept>
#include <cerrno>
#include <cstring>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <string_view>
#include <unordered_map>

#include "crust/util/error.hpp"
#include "io/file_buffer.hpp"
#include "io/mapped_file.hpp"
#include "io/point_sink.hpp"
#include "io/readers.hpp"
#include "io/staged_grid.hpp"
#include "io/position_bits.hpp"
#include "io/position_key.hpp"
#include "io/tile_split.hpp"
#include "io/tile_writer.hpp"
#include "crust/util/checksum.hpp"

namespace crust {

namespace {

using nlohmann::json;

void write_file(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (out.fail()) throw resource_error(path.string() + ": writing the tile failed (" + std::strerror(errno) + ")");
}

/// One glTF 2.0 binary file whose only mesh is the tile's Draco data (KHR_draco_mesh_compression):
/// positions in grid units, z-up like the tileset, turned y-up by the node (3D Tiles turns
/// glTF content back to z-up).
std::string tile_glb(const std::string& drc, const io::GridTile& tile) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "crust";
  tinygltf::Buffer buffer;
  buffer.data.assign(drc.begin(), drc.end());
  model.buffers.push_back(std::move(buffer));
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteLength = drc.size();
  model.bufferViews.push_back(view);
  tinygltf::Accessor positions;
  positions.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  positions.type = TINYGLTF_TYPE_VEC3;
  positions.count = tile.grid.size();
  for (int i = 0; i < 3; ++i) {
    positions.minValues.push_back(0);
    positions.maxValues.push_back(tile.high[i]);
  }
  tinygltf::Accessor indices;
  indices.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  indices.type = TINYGLTF_TYPE_SCALAR;
  indices.count = 3 * tile.triangles.size();
  model.accessors = {positions, indices};
  tinygltf::Primitive primitive;
  primitive.attributes["POSITION"] = 0;
  primitive.indices = 1;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  tinygltf::Value::Object draco_attributes{{"POSITION", tinygltf::Value(0)}};
  primitive.extensions["KHR_draco_mesh_compression"] = tinygltf::Value(tinygltf::Value::Object{
      {"bufferView", tinygltf::Value(0)}, {"attributes", tinygltf::Value(draco_attributes)}});
  tinygltf::Mesh mesh;
  mesh.primitives.push_back(primitive);
  model.meshes.push_back(mesh);
  tinygltf::Node node;
  node.mesh = 0;
  node.matrix = {1, 0, 0, 0, 0, 0, -1, 0, 0, 1, 0, 0, 0, 0, 0, 1};  // z-up to y-up
  model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes = {0};
  model.scenes.push_back(scene);
  model.defaultScene = 0;
  model.extensionsUsed = {"KHR_draco_mesh_compression"};
  model.extensionsRequired = {"KHR_draco_mesh_compression"};
  std::ostringstream out;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&model, out, false, true)) throw resource_error("glTF encoding failed");
  return out.str();
}

json box(const Vec3& centre, const std::array<double, 3>& half) {
  return json::array({centre.x, centre.y, centre.z, half[0], 0, 0, 0, half[1], 0, 0, 0, half[2]});
}

/// The tileset: a root without content over every tile (refine ADD); each tile's transform
/// scales its grid units by the step and moves them to its corner (double precision), and its
/// bounding box is in those grid units.
json tileset_json(const std::vector<TileEntry>& tiles, const Bounds& b, double step) {
  const double diagonal = std::max(b.diagonal(), step);
  json children = json::array();
  for (const TileEntry& t : tiles) {
    const Vec3 c{t.high[0] / 2, t.high[1] / 2, t.high[2] / 2};
    std::array<double, 3> half{};
    for (int i = 0; i < 3; ++i) half[i] = std::max(t.high[i] / 2, 0.5);
    children.push_back({{"transform", {step, 0, 0, 0, 0, step, 0, 0, 0, 0, step, 0, t.corner.x, t.corner.y, t.corner.z, 1}},
                        {"boundingVolume", {{"box", box(c, half)}}},
                        {"geometricError", 0},
                        {"content", {{"uri", t.glb}}},
                        {"extras", {{"drc", t.drc}, {"vertices", t.vertices}, {"faces", t.faces}}}});
  }
  std::array<double, 3> half{};
  for (int i = 0; i < 3; ++i) half[i] = b.empty() ? step : std::max((b.max[i] - b.min[i]) / 2, step);
  return {{"asset", {{"version", "1.1"}, {"generator", "crust"}}},
          {"geometricError", diagonal},
          {"extras", {{"crust", {{"position_step", step}, {"tiles", tiles.size()}}}}},
          {"root",
           {{"boundingVolume", {{"box", box(b.empty() ? Vec3{} : b.centre(), half)}}},
            {"geometricError", diagonal},
            {"refine", "ADD"},
            {"children", children}}}};
}

}  // namespace

namespace io {

void create_tileset_directory(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir / "tiles", ec);
  if (ec) throw resource_error(dir.string() + ": cannot create the tileset directory (" + ec.message() + ")");
}

/// Tile i of the tileset: `faces` of `mesh` on the grid of `step`, as tiles/NNNN.drc and .glb.
namespace {

EncodedTile encode_grid_tile(std::size_t i, const io::GridTile& tile, const OutputParams& params) {
  std::ostringstream name;
  name << "tiles/" << std::setw(4) << std::setfill('0') << i;
  EncodedTile out;
  TileEntry& e = out.entry;
  e.glb = name.str() + ".glb";
  e.drc = name.str() + ".drc";
  e.corner = tile.corner;
  e.vertices = tile.grid.size();
  e.faces = tile.triangles.size();
  for (int k = 0; k < 3; ++k) e.high[k] = tile.high[k];
  out.drc = io::encode_draco_tile(e.drc, tile, params.draco_compression_level);
  out.glb = tile_glb(out.drc, tile);
  return out;
}

}  // namespace

namespace {

void write_encoded_tile(const std::filesystem::path& dir, const EncodedTile& tile, std::uint64_t& bytes,
                        std::array<WrittenFile, 2>& written) {
  write_file(dir / tile.entry.drc, tile.drc);
  write_file(dir / tile.entry.glb, tile.glb);
  bytes = tile.drc.size() + tile.glb.size();
  written = {WrittenFile{tile.entry.drc, tile.drc.size(), bytes_checksum(tile.drc)},
             WrittenFile{tile.entry.glb, tile.glb.size(), bytes_checksum(tile.glb)}};
}

}  // namespace

void write_tiles(const std::filesystem::path& dir, std::span<const std::size_t> todo,
                 const std::function<Mesh(std::size_t)>& mesh_of, double step, const OutputParams& params,
                 const TileEncoder& encoder, std::vector<TileEntry>& tiles, std::vector<std::uint64_t>& bytes,
                 const TileBatchDone& batch_done) {
  const std::size_t threads = tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
  const std::size_t batch = 4 * std::max<std::size_t>(1, threads) * std::max<std::size_t>(1, encoder.workers);
  for (std::size_t first = 0; first < todo.size(); first += batch) {
    const std::span<const std::size_t> now = todo.subspan(first, std::min(batch, todo.size() - first));
    std::vector<EncodedTile> encoded(now.size());
    if (encoder.encode) {
      encoded = encoder.encode(now, mesh_of, step);
      if (encoded.size() != now.size()) throw std::logic_error("the tile encoder lost tiles");
    } else {
      tbb::parallel_for(std::size_t{0}, now.size(),
                        [&](std::size_t k) { encoded[k] = encode_tile(now[k], mesh_of(now[k]), step, params); });
    }
    std::vector<std::array<WrittenFile, 2>> written(now.size());
    tbb::parallel_for(std::size_t{0}, now.size(), [&](std::size_t k) {
      write_encoded_tile(dir, encoded[k], bytes[now[k]], written[k]);
      tiles[now[k]] = std::move(encoded[k].entry);
    });
    if (batch_done) batch_done(now, written);
  }
}

TilesetStats finish_tileset(const std::filesystem::path& dir, const std::vector<TileEntry>& tiles,
                            const std::vector<std::uint64_t>& bytes, const Bounds& bounds, double step) {
  const std::string text = tileset_json(tiles, bounds, step).dump(1);
  write_file(dir / "tileset.json", text);
  TilesetStats stats;
  stats.tiles = tiles.size();
  stats.position_step = step;
  stats.bytes = text.size();
  for (const std::uint64_t b : bytes) stats.bytes += b;
  return stats;
}

}  // namespace io

EncodedTile encode_tile(std::size_t i, const Mesh& mesh, double step, const OutputParams& params) {
  std::vector<FaceId> faces(mesh.triangles.size());
  for (std::size_t f = 0; f < faces.size(); ++f) faces[f] = static_cast<FaceId>(f);
  return io::encode_grid_tile(i, io::make_grid_tile(mesh, faces, step), params);
}

namespace {

/// Tile `faces` of `mesh` as a mesh of its own: the vertices its triangles use, in their
/// order in `mesh`, absolute (make_grid_tile then gives the tile the same grid points).
Mesh tile_mesh(const Mesh& mesh, const std::vector<FaceId>& faces) {
  std::vector<PointId> used;
  for (const FaceId f : faces) used.insert(used.end(), mesh.triangles[f].begin(), mesh.triangles[f].end());
  std::sort(used.begin(), used.end());
  used.erase(std::unique(used.begin(), used.end()), used.end());
  Mesh tile;
  for (const PointId v : used) tile.vertices.push_back(mesh.origin + mesh.vertices[v]);
  for (const FaceId f : faces) {
    Triangle t{};
    for (int k = 0; k < 3; ++k)
      t[k] = static_cast<PointId>(std::lower_bound(used.begin(), used.end(), mesh.triangles[f][k]) - used.begin());
    tile.triangles.push_back(t);
  }
  return tile;
}

}  // namespace

TilesetStats write_tileset(const std::filesystem::path& dir, const Mesh& mesh, const OutputParams& params,
                           const TileEncoder& encoder) {
  using namespace io;
  create_tileset_directory(dir);
  const double step =
      io::tile_grid_step(mesh, io::collision_free_position_bits(mesh, params.draco_position_bits, dir.string()));
  const std::vector<std::vector<FaceId>> parts = io::split_into_tiles(mesh, params.tile_max_faces);
  std::vector<TileEntry> tiles(parts.size());
  std::vector<std::uint64_t> bytes(parts.size(), 0);
  std::vector<std::size_t> all(parts.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  write_tiles(dir, all, [&](std::size_t i) { return tile_mesh(mesh, parts[i]); }, step, params, encoder, tiles, bytes);
  Bounds b;
  for (const Vec3& v : mesh.vertices) b.extend(mesh.origin + v);
  return finish_tileset(dir, tiles, bytes, b, step);
}

namespace {

std::filesystem::path tileset_file(const std::filesystem::path& path) {
  return std::filesystem::is_directory(path) ? path / "tileset.json" : path;
}

json parse_tileset(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw input_error(file.string(), "cannot open the tileset");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw input_error(file.string(), std::string("not a tileset: ") + e.what());
  }
}

}  // namespace

void for_each_tile(const std::filesystem::path& path, const TileVisitor& visit) {
  const std::filesystem::path file = tileset_file(path);
  const json doc = parse_tileset(file);
  if (!doc.contains("root") || !doc["root"].contains("children"))
    throw input_error(file.string(), "not a crust tileset: no root.children");
  for (const json& child : doc["root"]["children"]) {
    if (!child.contains("extras") || !child["extras"].contains("drc"))
      throw input_error(file.string(), "a tile without extras.drc (not written by crust)");
    const std::filesystem::path drc = file.parent_path() / child["extras"]["drc"].get<std::string>();
    const io::MappedFile data(drc);
    io::PointSink sink;
    std::vector<Triangle> faces;
    io::read_draco(drc.string(), std::string_view(static_cast<const char*>(data.data()), data.size()), sink, &faces);
    const std::vector<Vec3> positions = sink.take();
    for (const Triangle& t : faces)
      if (t[0] >= positions.size() || t[1] >= positions.size() || t[2] >= positions.size())
        throw input_error(drc.string(), "a triangle refers to a missing vertex");
    visit(positions, faces);
  }
}

std::uint64_t tileset_faces(const std::filesystem::path& path) {
  const json doc = parse_tileset(tileset_file(path));
  std::uint64_t faces = 0;
  if (doc.contains("root") && doc["root"].contains("children"))
    for (const json& child : doc["root"]["children"])
      faces += child.value("extras", json::object()).value("faces", std::uint64_t{0});
  return faces;
}

Bounds tileset_bounds(const std::filesystem::path& path) {
  const std::filesystem::path file = tileset_file(path);
  const json doc = parse_tileset(file);
  Bounds b;
  try {
    const json& box = doc.at("root").at("boundingVolume").at("box");
    const auto at = [&](std::size_t i) { return box.at(i).get<double>(); };
    const Vec3 centre{at(0), at(1), at(2)}, half{at(3), at(7), at(11)};
    b.extend(centre - half);
    b.extend(centre + half);
  } catch (const json::exception& e) {
    throw input_error(file.string(), std::string("no root bounding box: ") + e.what());
  }
  return b;
}

Mesh read_tileset(const std::filesystem::path& path) {
  io::PositionWelder welder;  // shared vertices once: a position seen in an earlier tile is that vertex again
  std::vector<Vec3> positions;
  Mesh mesh;
  for_each_tile(path, [&](const std::vector<Vec3>& tile, const std::vector<Triangle>& faces) {
    std::vector<PointId> local;
    for (const Vec3& p : tile) {
      const auto [vertex, fresh] = welder.add(p);
      if (fresh) positions.push_back(p);
      local.push_back(vertex);
    }
    for (const Triangle& t : faces) mesh.triangles.push_back({local[t[0]], local[t[1]], local[t[2]]});
  });
  Bounds b;
  for (const Vec3& p : positions) b.extend(p);
  mesh.origin = b.empty() ? Vec3{} : b.centre();
  mesh.vertices.reserve(positions.size());
  for (const Vec3& p : positions) mesh.vertices.push_back(p - mesh.origin);
  return mesh;
}

bool is_tileset_path(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return std::filesystem::exists(path / "tileset.json", ec);
  return path.filename() == "tileset.json";
}

double tileset_position_step(const std::filesystem::path& path) {
  const json doc = parse_tileset(tileset_file(path));
  const auto& extras = doc.value("extras", json::object());
  if (!extras.contains("crust")) return 0;
  return extras["crust"].value("position_step", 0.0);
}

std::filesystem::path tileset_directory(const std::filesystem::path& output) {
  if (io::lowercase_extension(output) != ".drc") return {};
  return output.parent_path() / output.stem();
}

}  // namespace crust
