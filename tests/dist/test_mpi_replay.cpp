// The replay in parts over the ranks (replay_on_ranks, decimate.replay_on_ranks): on 2, 3
// and 4 ranks the mesh is, byte for byte, what one process writes replaying in as many parts
// one after another (run.debug_replay_parts), so the ranks' copies of the merge graph and the
// gathering lose nothing; and it has the single process's vertex set and topology (every
// input point a vertex, genus, boundary loops, the triangle count of a closed surface), its
// triangles differing only near the parts' borders. Every rank wrote a share. A tileset's
// exact positions are restored on the ranks before the parts come to rank 0.
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "crust/io/mesh_io.hpp"
#include "crust/io/tileset.hpp"
#include "crust/mesh/mesh_topology.hpp"
#include "dist/mpi_support.hpp"
#include "support/cli.hpp"
#include "support/open_surfaces.hpp"
#include "support/surfaces.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

namespace fs = std::filesystem;

struct Surface {
  std::string stem;
  std::vector<Vec3> points;
  int genus;  // -1: open
  std::size_t boundary_loops;
};

std::vector<std::string> args(const fs::path& in, const fs::path& out, std::size_t points) {
  return {"reconstruct", in.string(), out.string(), "-t", "1", "--set",
          "decimate.target_points=" + std::to_string(points / 4), "--report", out.string() + ".json"};
}

const nlohmann::json& stage_of(const nlohmann::json& report, const std::string& name) {
  for (const auto& st : report["stages"])
    if (st["name"] == name) return st;
  throw std::runtime_error("no stage " + name);
}

TEST(MpiReplay, EachRankReplaysAPartAndTheMeshIsTheOneProcessReplayInAsManyParts) {
  test::TempDir dir("mpi-replay");
  const std::vector<Surface> surfaces = {{"sphere", test::sphere_uniform(40000, 1.0, {}, 41), 0, 0},
                                         {"torus", test::torus(40000, 1.0, 0.35, 42), 1, 0},
                                         {"hemisphere", test::hemisphere(30000, 43), -1, 1}};
  for (const Surface& s : surfaces) {
    SCOPED_TRACE(s.stem);
    const fs::path in = dir / (s.stem + ".xyz");
    test::write_xyz(in, s.points);
    const fs::path whole = dir / (s.stem + "-one.ply");
    ASSERT_EQ(test::run_cli(args(in, whole, s.points.size())).status, 0);
    const Mesh one = read_mesh(whole);
    const Topology one_topology = analyze_topology(one);
    for (const int ranks : {2, 3, 4}) {
      SCOPED_TRACE(testing::Message() << ranks << " ranks");
      const fs::path parts = dir / (s.stem + "-parts" + std::to_string(ranks) + ".ply");
      std::vector<std::string> a = args(in, parts, s.points.size());
      a.insert(a.end(), {"--set", "run.debug_replay_parts=" + std::to_string(ranks)});
      const auto in_parts = test::run_cli(a);
      ASSERT_EQ(in_parts.status, 0) << in_parts.err;
      const fs::path out = dir / (s.stem + "-" + std::to_string(ranks) + ".ply");
      const auto r = run_mpi(ranks, args(in, out, s.points.size()));
      ASSERT_EQ(r.status, 0) << r.err;
      EXPECT_TRUE(has(r.err, "replay in parts over " + std::to_string(ranks) + " ranks")) << r.err;
      EXPECT_TRUE(test::read_text(out) == test::read_text(parts)) << "the ranks' mesh is not the parts' in one process";
      const Mesh m = read_mesh(out);
      EXPECT_EQ(m.vertices.size(), s.points.size()) << "every point is a vertex";
      const Topology t = analyze_topology(m);
      EXPECT_EQ(t.boundary_loops, s.boundary_loops);
      EXPECT_EQ(t.boundary_loops, one_topology.boundary_loops);
      EXPECT_EQ(t.nonmanifold_edges, 0u);
      EXPECT_EQ(t.nonmanifold_vertices, 0u);
      EXPECT_EQ(t.duplicate_triangles, 0u);
      EXPECT_TRUE(t.is_consistently_oriented());
      EXPECT_EQ(t.components, one_topology.components);
      if (s.genus >= 0) {
        EXPECT_EQ(t.genus(), s.genus);
        EXPECT_EQ(m.triangles.size(), one.triangles.size()) << "a closed surface of as many vertices";
      }
      const nlohmann::json report = nlohmann::json::parse(test::read_text(out.string() + ".json"));
      const nlohmann::json& replay = stage_of(report, "replay");
      ASSERT_EQ(replay["ranks"].get<double>(), ranks) << replay;
      EXPECT_GT(replay["deferred_splits"].get<double>(), 0) << "the border replay had work";
      double written = 0;
      for (int k = 0; k < ranks; ++k) {
        const std::string rank = "rank" + std::to_string(k) + "_";
        EXPECT_GT(replay[rank + "vertices"].get<double>(), 0.3 * static_cast<double>(s.points.size()) / ranks) << k;
        if (k > 0) {
          EXPECT_GT(replay[rank + "bytes_sent"].get<double>(), 0) << k;
        }
        written += replay[rank + "vertices"].get<double>();
      }
      EXPECT_LE(written, static_cast<double>(s.points.size()));
    }
  }
  for (const std::string& name : test::dir_entries(dir.path())) EXPECT_EQ(name.find(".rank-"), std::string::npos) << name;
}

TEST(MpiReplay, ATilesetFromThePartsIsTheOneProcessPartsTilesetFileForFile) {
  // The parts' staged mesh written as a tileset whose tiles every rank encodes.
  test::TempDir dir("mpi-replay-tiles");
  const std::vector<Vec3> points = test::torus(30000, 1.0, 0.35, 44);
  test::write_xyz(dir / "in.xyz", points);
  const auto tiled = [&](const std::string& out) {
    std::vector<std::string> a = args(dir / "in.xyz", dir / (out + ".drc"), points.size());
    a.insert(a.end(), {"--set", "output.tiles=true", "--set", "output.tile_max_faces=4000"});
    return a;
  };
  std::vector<std::string> a = tiled("parts");
  a.insert(a.end(), {"--set", "run.debug_replay_parts=2"});
  ASSERT_EQ(test::run_cli(a).status, 0);
  const auto r = run_mpi(2, tiled("ranks"));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto expected = files_under(dir / "parts"), got = files_under(dir / "ranks");
  ASSERT_GT(expected.size(), 10u);
  EXPECT_EQ(got.size(), expected.size());
  for (const auto& [name, bytes] : expected) {
    const auto it = got.find(name);
    ASSERT_NE(it, got.end()) << name;
    EXPECT_TRUE(it->second == bytes) << name << " differs";
  }
  const Mesh mesh = read_tileset(dir / "ranks");
  EXPECT_EQ(mesh.vertices.size(), points.size()) << "every point is a vertex";
  EXPECT_EQ(analyze_topology(mesh).genus(), 1);
  // The exact positions were restored on both ranks, then the parts came to rank 0.
  const nlohmann::json report = nlohmann::json::parse(test::read_text(dir / "ranks.drc.json"));
  const nlohmann::json& positions = stage_of(report, "input_positions");
  ASSERT_EQ(positions["ranks"].get<double>(), 2) << positions;
  EXPECT_GT(positions["rank1_vertices"].get<double>(), 0.3 * static_cast<double>(points.size()) / 2) << positions;
  EXPECT_EQ(positions["vertices"].get<double>(), static_cast<double>(points.size())) << positions;
  EXPECT_TRUE(positions.contains("gather_seconds")) << positions;
}

TEST(MpiReplay, ARankKilledInTheReplayStopsTheJobAndARerunGivesTheSameMesh) {
  // Rank 1 dies (SIGKILL) while it holds its share of the merge graph: mpirun stops rank 0,
  // whose cleanup leaves no output, no temporary and no work directory of its own; the
  // killed rank's stale directory stays, a rerun takes it over and writes the mesh of one
  // process replaying in two parts.
  test::TempDir dir("mpi-kill-replay");
  const std::vector<Vec3> points = test::sphere_uniform(30000, 1.0, {}, 45);
  test::write_xyz(dir / "in.xyz", points);
  std::vector<std::string> one = args(dir / "in.xyz", dir / "one.ply", points.size());
  one.insert(one.end(), {"--set", "run.debug_replay_parts=2"});
  ASSERT_EQ(test::run_cli(one).status, 0);
  std::vector<std::string> a = args(dir / "in.xyz", dir / "out.ply", points.size());
  a.insert(a.end(), {"--workdir", (dir / "work").string()});
  int status = 0;
  ASSERT_NO_FATAL_FAILURE(
      kill_rank_one(a, "CRUST_DEBUG_PAUSE_IN_REPLAY_MS=30000", dir / "work.rank-1", "merges.bin", dir / "killed.log", status));
  EXPECT_NE(status, 0);
  const std::string log = test::read_text(dir / "killed.log");
  EXPECT_TRUE(has(log, "stopped by SIGTERM")) << log;
  EXPECT_EQ(test::dir_entries(dir.path()),
            (std::vector<std::string>{"in.xyz", "killed.log", "one.ply", "one.ply.json", "work.rank-1"}))
      << log;
  const auto again = run_mpi(2, a);
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_TRUE(test::read_text(dir / "one.ply") == test::read_text(dir / "out.ply"));
}

}  // namespace
}  // namespace crust
