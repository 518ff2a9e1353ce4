// End-to-end tests of tiled output: `crust reconstruct ... out.drc` with output.tiles, or with
// a mesh whose single .drc would not fit the memory budget, writes a tileset directory
// instead, atomically; `crust inspect` reads it as one mesh.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "crust/io/mesh_io.hpp"
#include "support/cli.hpp"
#include "support/cli_checks.hpp"
#include "support/surfaces.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

using test::has;
using test::run_cli;

struct Files {
  test::TempDir dir{"cli-tiles"};
  std::string path(const std::string& name) const { return (dir / name).string(); }
};

TEST(CliTiles, TiledOutputIsOneClosedMeshWithEveryPointAVertex) {
  const Files files;
  const std::vector<Vec3> points = test::sphere_uniform(4000, 1.0, {3.5, -2.0, 1.25}, 17);
  test::write_xyz(files.path("sphere.xyz"), points);
  const auto r = run_cli({"reconstruct", files.path("sphere.xyz"), files.path("sphere.drc"), "--set",
                          "output.tiles=true", "--set", "output.tile_max_faces=1500"});
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream in(files.dir / "sphere" / "tileset.json");
  const nlohmann::json doc = nlohmann::json::parse(in);
  std::size_t faces = 0, tiles = 0;
  for (const auto& tile : doc["root"]["children"]) {
    EXPECT_LE(tile["extras"]["faces"].get<std::size_t>(), 1500u);
    faces += tile["extras"]["faces"].get<std::size_t>();
    ++tiles;
  }
  EXPECT_EQ(faces, 2 * points.size() - 4);  // a closed genus-0 mesh through every point
  EXPECT_GE(tiles, faces / 1500);
  EXPECT_TRUE(has(r.err, "3D Tiles 1.1 tileset of " + std::to_string(tiles) + " tiles")) << r.err;
  EXPECT_FALSE(std::filesystem::exists(files.path("sphere.drc"))) << "no empty single file beside the tileset";
  EXPECT_TRUE(std::filesystem::exists(files.dir / "sphere" / "tileset.json"));
  const auto inspected = run_cli({"inspect", files.path("sphere"), "--points", files.path("sphere.xyz"), "--json"});
  ASSERT_EQ(inspected.status, 0) << inspected.err;
  for (const char* key : {"\"vertices\": 4000", "\"faces\": 7996", "\"boundary_loops\": 0", "\"components\": 1",
                          "\"non_manifold_edges\": 0", "\"genus\": 0", "\"used_input_fraction\": 1"})
    EXPECT_TRUE(has(inspected.out, key)) << key << "\n" << inspected.out;
  // no temporary left beside it
  for (const std::string& name : test::dir_entries(files.dir.path())) EXPECT_EQ(name.find(".tmp-"), std::string::npos) << name;
}

TEST(CliTiles, ARerunReplacesTheTilesetAndAFailedRunLeavesTheOldOne) {
  const Files files;
  test::write_xyz(files.path("a.xyz"), test::sphere_uniform(3000, 1.0, {}, 5));
  const std::vector<std::string> tiled{"--set", "output.tiles=true", "--set", "output.tile_max_faces=1000"};
  std::vector<std::string> args{"reconstruct", files.path("a.xyz"), files.path("a.drc")};
  args.insert(args.end(), tiled.begin(), tiled.end());
  ASSERT_EQ(run_cli(args).status, 0);
  const auto first = test::dir_entries(files.dir / "a" / "tiles");
  EXPECT_GE(first.size(), 12u);  // about 6000 triangles in tiles of 1000 at most: a .glb and a .drc each
  std::vector<std::string> fewer = args;
  fewer.back() = "output.tile_max_faces=3000";
  ASSERT_EQ(run_cli(fewer).status, 0);
  const std::size_t second = test::dir_entries(files.dir / "a" / "tiles").size();
  EXPECT_LT(second, first.size()) << "the earlier tiles are gone";
  EXPECT_GE(second, 4u);
  // a run that fails (an unreadable input) leaves the tileset as it was
  test::write_text(files.path("bad.xyz"), "1 2\n");
  std::vector<std::string> bad{"reconstruct", files.path("bad.xyz"), files.path("a.drc")};
  bad.insert(bad.end(), tiled.begin(), tiled.end());
  EXPECT_NE(run_cli(bad).status, 0);
  EXPECT_EQ(test::dir_entries(files.dir / "a" / "tiles").size(), second);
}

TEST(CliTiles, ADirectoryThatIsNotCrustsTilesetIsRefusedBeforeAnyWorkAndKeptWhole) {
  // issue 36: a tileset.json of someone else's, the input and an index.html in the way
  const Files files;
  const std::filesystem::path out = files.dir / "out";
  std::filesystem::create_directory(out);
  test::write_text(out / "tileset.json", "{}");
  test::write_xyz(out / "scan.xyz", test::sphere_uniform(2000, 1.0, {}, 3));
  test::write_text(out / "index.html", "x\n");
  const std::string scan = test::read_text(out / "scan.xyz");
  const auto r = run_cli({"reconstruct", (out / "scan.xyz").string(), files.path("out.drc"), "--set", "output.tiles=true"});
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_TRUE(has(r.err, "lies inside " + out.string() + ", the directory a tileset output replaces")) << r.err;
  EXPECT_FALSE(has(r.err, "[grid]")) << "refused before any work\n" << r.err;
  // the input elsewhere: the directory itself is refused
  test::write_xyz(files.path("elsewhere.xyz"), test::sphere_uniform(2000, 1.0, {}, 3));
  const auto in_the_way =
      run_cli({"reconstruct", files.path("elsewhere.xyz"), files.path("out.drc"), "--set", "output.tiles=true"});
  EXPECT_EQ(in_the_way.status, 1) << in_the_way.err;
  EXPECT_TRUE(has(in_the_way.err, out.string() + ": the tileset's directory is in the way")) << in_the_way.err;
  EXPECT_FALSE(has(in_the_way.err, "[grid]")) << "refused before any work\n" << in_the_way.err;
  EXPECT_EQ(test::dir_entries(out), (std::vector<std::string>{"index.html", "scan.xyz", "tileset.json"}));
  EXPECT_EQ(test::read_text(out / "scan.xyz"), scan);
  // crust's own tileset with a file of the user's added to it is not replaced either
  test::write_xyz(files.path("a.xyz"), test::sphere_uniform(2000, 1.0, {}, 5));
  const std::vector<std::string> tiled{"reconstruct", files.path("a.xyz"), files.path("a.drc"), "--set",
                                       "output.tiles=true"};
  ASSERT_EQ(run_cli(tiled).status, 0);
  test::write_text(files.dir / "a" / "index.html", "mine\n");
  const auto again = run_cli(tiled);
  EXPECT_EQ(again.status, 1) << again.err;
  EXPECT_TRUE(has(again.err, "index.html, which crust did not write")) << again.err;
  EXPECT_EQ(test::read_text(files.dir / "a" / "index.html"), "mine\n");
  EXPECT_TRUE(std::filesystem::exists(files.dir / "a" / "tileset.json")) << "the old tileset stays whole";
}

TEST(CliTiles, AMeshBeyondTheMemoryBudgetIsTiledWithoutAsking) {
  const Files files;
  test::write_xyz(files.path("b.xyz"), test::sphere_uniform(6000, 1.0, {}, 9));
  const auto r = run_cli({"reconstruct", files.path("b.xyz"), files.path("b.drc"), "--set", "grid.memory_budget=1MiB",
                          "--set", "output.tile_max_faces=4000"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(has(r.err, "beyond grid.memory_budget")) << r.err;
  EXPECT_TRUE(std::filesystem::exists(files.dir / "b" / "tileset.json"));
  const auto single = run_cli({"reconstruct", files.path("b.xyz"), files.path("c.drc")});
  ASSERT_EQ(single.status, 0) << single.err;
  EXPECT_TRUE(std::filesystem::is_regular_file(files.path("c.drc"))) << "a mesh that fits stays one file";
}

TEST(CliTiles, AJobSkipsAnInputWhoseTilesetIsNewer) {
  const Files files;
  test::write_xyz(files.path("s.xyz"), test::sphere_uniform(2000, 1.0, {}, 3));
  test::write_text(files.path("job.toml"), "inputs = [\"s.xyz\"]\n[output]\npath = \"out/{stem}.drc\"\ntiles = true\n"
                                           "tile_max_faces = 1000\n");
  const auto first = run_cli({"run", files.path("job.toml")});
  ASSERT_EQ(first.status, 0) << first.err;
  EXPECT_TRUE(std::filesystem::exists(files.dir / "out" / "s" / "tileset.json"));
  const auto second = run_cli({"run", files.path("job.toml")});
  ASSERT_EQ(second.status, 0) << second.err;
  EXPECT_TRUE(has(second.err, (files.dir / "out" / "s").string() + " is newer, skipped")) << second.err;
}

}  // namespace
}  // namespace crust
