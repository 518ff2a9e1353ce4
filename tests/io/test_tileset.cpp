// Tiled output (3D Tiles 1.1): tiles decode, share their seam vertices exactly, join into the
// mesh that was written, keep the precision of georeferenced coordinates, and tileset.json
// has the schema's required fields.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "crust/io/mesh_io.hpp"
#include "crust/io/tileset.hpp"
#include "crust/mesh/mesh_topology.hpp"
#include "io/tile_split.hpp"
#include "io_test_support.hpp"
#include "support/cli.hpp"
#include "support/meshes.hpp"

namespace crust {
namespace {

using test::TempDir;
using nlohmann::json;

json read_json(const std::filesystem::path& path) {
  std::ifstream in(path);
  return json::parse(in);
}

/// The 2000-vertex torus (50 x 40 grid), at `origin`.
Mesh torus_at(const Vec3& origin) {
  Mesh mesh = test::torus_grid(50, 40, 20.0, 5.0);
  mesh.origin = origin;
  return mesh;
}

TEST(Tileset, TilesJoinIntoTheWrittenMeshWithoutCracks) {
  const TempDir dir("tileset");
  const Mesh mesh = torus_at({0, 0, 0});
  OutputParams params;
  params.tile_max_faces = 500;  // 4000 triangles: 8 tiles
  const TilesetStats stats = write_tileset(dir.path() / "torus", mesh, params);
  EXPECT_EQ(stats.tiles, 8u);
  const Mesh joined = read_tileset(dir.path() / "torus");
  const Topology t = analyze_topology(joined);
  EXPECT_EQ(joined.vertices.size(), mesh.vertices.size());  // each seam vertex welded once
  EXPECT_EQ(joined.triangles.size(), mesh.triangles.size());
  EXPECT_TRUE(t.is_closed_manifold());
  EXPECT_EQ(t.euler_characteristic, 0);
  EXPECT_EQ(t.components, 1u);
  // every vertex within half a grid step of its own position, per coordinate
  const double step = stats.position_step;
  EXPECT_GT(step, 0);
  EXPECT_DOUBLE_EQ(tileset_position_step(dir.path() / "torus"), step);
  for (const Vec3& v : joined.vertices) {  // bit for bit on the shared grid
    const Vec3 p = joined.origin + v;
    for (int i = 0; i < 3; ++i) EXPECT_EQ(p[i] / step, std::round(p[i] / step));
  }
  std::vector<Vec3> written;
  for (const Vec3& v : mesh.vertices) written.push_back(mesh.origin + v);
  for (const Vec3& v : joined.vertices) {
    const Vec3 p = joined.origin + v;
    double best = 1e300;
    for (const Vec3& w : written)
      best = std::min(best, std::max({std::fabs(p.x - w.x), std::fabs(p.y - w.y), std::fabs(p.z - w.z)}));
    EXPECT_LE(best, 0.5 * step + 1e-12);
  }
}

TEST(Tileset, EveryTileDecodesWithDracosOwnDecoderAndIsValidGlb) {
  if (!std::filesystem::exists("/usr/bin/draco_decoder")) GTEST_SKIP() << "draco_decoder (Debian draco) absent";
  const TempDir dir("tileset_decode");
  OutputParams params;
  params.tile_max_faces = 1000;
  write_tileset(dir.path() / "t", torus_at({0, 0, 0}), params);
  const json doc = read_json(dir.path() / "t" / "tileset.json");
  std::size_t faces = 0;
  for (const json& child : doc["root"]["children"]) {
    const auto drc = dir.path() / "t" / child["extras"]["drc"].get<std::string>();
    const auto out = dir.path() / "decoded.obj";
    const test::CliResult r = test::run_program("/usr/bin/draco_decoder", {"-i", drc.string(), "-o", out.string()});
    EXPECT_EQ(r.status, 0) << drc << ": " << r.err;
    std::ifstream obj(out);
    std::string line;
    while (std::getline(obj, line)) faces += line.rfind("f ", 0) == 0 ? 1 : 0;
    // the glb: the binary glTF header, version 2, and the Draco extension required
    const std::string glb = test::read_text(dir.path() / "t" / child["content"]["uri"].get<std::string>());
    ASSERT_GE(glb.size(), 20u);
    EXPECT_EQ(glb.substr(0, 4), "glTF");
    EXPECT_NE(glb.find("KHR_draco_mesh_compression"), std::string::npos);
    EXPECT_NE(glb.find("extensionsRequired"), std::string::npos);
  }
  EXPECT_EQ(faces, 4000u);
}

TEST(Tileset, TilesetJsonHasThe3DTilesRequiredFields) {
  const TempDir dir("tileset_schema");
  OutputParams params;
  params.tile_max_faces = 1000;
  write_tileset(dir.path() / "t", torus_at({0, 0, 0}), params);
  const json doc = read_json(dir.path() / "t" / "tileset.json");
  ASSERT_TRUE(doc.contains("asset"));
  EXPECT_EQ(doc["asset"]["version"], "1.1");
  ASSERT_TRUE(doc["geometricError"].is_number());
  const json& root = doc["root"];
  ASSERT_TRUE(root["geometricError"].is_number());
  ASSERT_EQ(root["boundingVolume"]["box"].size(), 12u);
  EXPECT_TRUE(root["refine"] == "ADD" || root["refine"] == "REPLACE");
  std::set<std::string> uris;
  for (const json& child : root["children"]) {
    ASSERT_TRUE(child["geometricError"].is_number());
    ASSERT_EQ(child["boundingVolume"]["box"].size(), 12u);
    ASSERT_EQ(child["transform"].size(), 16u);
    const std::string uri = child["content"]["uri"];
    EXPECT_TRUE(std::filesystem::exists(dir.path() / "t" / uri)) << uri;
    uris.insert(uri);
  }
  EXPECT_EQ(uris.size(), root["children"].size());
}

TEST(Tileset, GeoreferencedCoordinatesKeepTheirPrecision) {
  // UTM-sized: 6,000 km from the origin, where float32 keeps only about 0.5 m
  const TempDir dir("tileset_utm");
  const Mesh mesh = torus_at({512345.25, 6012345.5, 120.0});
  OutputParams params;
  params.tile_max_faces = 700;
  const TilesetStats stats = write_tileset(dir.path() / "utm", mesh, params);
  const Mesh joined = read_tileset(dir.path() / "utm");
  EXPECT_EQ(joined.vertices.size(), mesh.vertices.size());
  EXPECT_LT(stats.position_step, 0.01);
  for (std::size_t i = 0; i < mesh.vertices.size(); i += 37) {
    const Vec3 w = mesh.origin + mesh.vertices[i];
    double best = 1e300;
    for (const Vec3& v : joined.vertices) {
      const Vec3 p = joined.origin + v;
      best = std::min(best, std::max({std::fabs(p.x - w.x), std::fabs(p.y - w.y), std::fabs(p.z - w.z)}));
    }
    EXPECT_LE(best, 0.5 * stats.position_step + 1e-9);
  }
}

TEST(Tileset, SplitKeepsEveryTriangleOnceInTilesOfTheLimit) {
  const Mesh mesh = torus_at({0, 0, 0});
  const auto tiles = io::split_into_tiles(mesh, 333);
  std::vector<int> seen(mesh.triangles.size(), 0);
  for (const auto& tile : tiles) {
    EXPECT_LE(tile.size(), 333u);
    for (const FaceId f : tile) ++seen[f];
  }
  for (const int s : seen) EXPECT_EQ(s, 1);
}

TEST(Tileset, AMalformedTilesetNamesTheFile) {
  const TempDir dir("tileset_bad");
  std::filesystem::create_directories(dir.path() / "t");
  test::write_text(dir.path() / "t" / "tileset.json", "{\"asset\": {\"version\": \"1.1\"}, \"root\": ");
  try {
    read_mesh(dir.path() / "t");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("tileset.json"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace crust
