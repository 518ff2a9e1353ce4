// One input decimated over the ranks of an MPI job (decimate_on_ranks): on 1, 2, 3 and 4
// ranks the mesh is the single process's byte for byte (the same merge forest, the same
// reduced points, the same replay), right (topology, every point a vertex), and every rank
// owned a share; a nearest neighbour beyond the halo widens it; a rank that fails stops the
// job with its error and leaves nothing behind.
#include <gtest/gtest.h>

#include <cmath>
#include <csignal>
#include <filesystem>
#include <map>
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

/// A height field on an exact lattice, flat on one half: every distance there is tied.
std::vector<Vec3> lattice_height_field(int side) {
  std::vector<Vec3> points;
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < side; ++j) {
      const double x = -1 + 2.0 * i / (side - 1), y = -1 + 2.0 * j / (side - 1);
      points.push_back({x, y, x < 0 ? 0.0 : 0.3 * std::sin(3 * x) * std::cos(2 * y)});
    }
  return points;
}

struct Surface {
  std::string stem;
  std::vector<Vec3> points;
  int genus;              // -1: open
  std::size_t boundary_loops;
};

/// The arguments of one reconstruction, decimated to a quarter (a budget-bound input). Rank 0
/// replays alone (decimate.replay_on_ranks = false), so that the mesh is the single process's
/// byte for byte when the steps over the ranks are; test_mpi_replay.cpp tests the replay in
/// parts over the ranks.
std::vector<std::string> decimated(const fs::path& in, const fs::path& out, std::size_t points) {
  return {"reconstruct", in.string(), out.string(), "-t", "1", "--set",
          "decimate.target_points=" + std::to_string(points / 4), "--report", out.string() + ".json",
          "--set", "decimate.replay_on_ranks=false"};
}

TEST(MpiDecimation, OneInputOnOneToFourRanksIsTheSingleProcessMeshByteForByte) {
  test::TempDir dir("mpi-decimation");
  const std::vector<Surface> surfaces = {{"sphere", test::sphere_uniform(24000, 1.0, {}, 21), 0, 0},
                                         {"torus", test::torus(30000, 1.0, 0.35, 22), 1, 0},
                                         {"hemisphere", test::hemisphere(20000, 23), -1, 1},
                                         {"lattice", lattice_height_field(140), -1, 1}};
  for (const Surface& s : surfaces) {
    const fs::path in = dir / (s.stem + ".xyz");
    test::write_xyz(in, s.points);
    const auto one = test::run_cli(decimated(in, dir / (s.stem + "-one.ply"), s.points.size()));
    ASSERT_EQ(one.status, 0) << one.err;
    const std::string expected = test::read_text(dir / (s.stem + "-one.ply"));
    const Mesh mesh = read_mesh(dir / (s.stem + "-one.ply"));
    EXPECT_EQ(mesh.vertices.size(), s.points.size()) << s.stem << ": every point is a vertex";
    const Topology topology = analyze_topology(mesh);
    if (s.genus >= 0) {
      EXPECT_EQ(topology.genus(), s.genus) << s.stem;
    }
    EXPECT_EQ(topology.boundary_loops, s.boundary_loops) << s.stem;
    for (const int ranks : {1, 2, 3, 4}) {
      const fs::path out = dir / (s.stem + "-" + std::to_string(ranks) + ".ply");
      const auto r = run_mpi(ranks, decimated(in, out, s.points.size()));
      ASSERT_EQ(r.status, 0) << r.err;
      EXPECT_TRUE(test::read_text(out) == expected) << s.stem << " on " << ranks << " ranks differs";
      const nlohmann::json report = nlohmann::json::parse(test::read_text(out.string() + ".json"));
      const nlohmann::json* stage = nullptr;
      for (const auto& st : report["stages"])
        if (st["name"] == "decimate") stage = &st;
      ASSERT_NE(stage, nullptr) << s.stem;
      const auto& counts = *stage;
      if (ranks == 1) {
        EXPECT_FALSE(counts.contains("ranks")) << "one rank is one process";
        continue;
      }
      EXPECT_TRUE(has(r.err, "decimation over " + std::to_string(ranks) + " ranks")) << r.err;
      ASSERT_EQ(counts["ranks"].get<double>(), ranks);
      double owned = 0;
      for (int k = 0; k < ranks; ++k) {
        const std::string rank = "rank" + std::to_string(k) + "_";
        owned += counts[rank + "points"].get<double>();
        EXPECT_GT(counts[rank + "points"].get<double>(), 0.5 * static_cast<double>(s.points.size()) / ranks / 2)
            << s.stem << ": rank " << k << " got a share of the cells";
        EXPECT_GT(counts[rank + "bytes_sent"].get<double>(), 0) << s.stem << ": rank " << k;
      }
      EXPECT_EQ(owned, static_cast<double>(s.points.size())) << s.stem << ": every point owned once";
    }
    // The ranks' work directories are gone with the run.
    for (const std::string& name : test::dir_entries(dir.path())) EXPECT_EQ(name.find(".rank-"), std::string::npos) << name;
  }
}

TEST(MpiDecimation, ANeighbourBeyondTheHaloIsAskedOfEveryRankAndTheMeshStaysTheSame) {
  // A lone point far from the sphere: its nearest neighbour lies many cells away, beyond
  // the one-cell halo, so the level is sent again with a halo that reaches it.
  test::TempDir dir("mpi-halo");
  std::vector<Vec3> points = test::sphere_uniform(20000, 1.0, {}, 31);
  points.push_back({2.0, 0.0, 0.0});
  test::write_xyz(dir / "in.xyz", points);
  std::vector<std::string> args = decimated(dir / "in.xyz", dir / "one.ply", points.size());
  args.insert(args.end(), {"--set", "outliers.method=none", "--set", "denoise.method=none"});
  ASSERT_EQ(test::run_cli(args).status, 0);
  args[2] = (dir / "two.ply").string();
  args[8] = (dir / "two.ply.json").string();
  const auto r = run_mpi(2, args);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(has(r.err, "1 nearest neighbours lie beyond the ranks' halo of 1 cells: asked of every rank")) << r.err;
  EXPECT_FALSE(has(r.err, "sending the level again")) << "one far point widens no halo: " << r.err;
  EXPECT_TRUE(test::read_text(dir / "one.ply") == test::read_text(dir / "two.ply"));
}

TEST(MpiDecimation, StrayPointsAreAskedOfEveryRankAndManyWidenTheHaloAndTheMeshStaysTheSame) {
  // Points scattered in a box around a sphere (no outlier removal): the few whose nearest
  // neighbour the halo cannot prove are asked of every rank, level after level. With cells
  // of about one point (grid.points_per_cell = 1) most of the first level's are, more than
  // the ranks ask (4096), so that level is sent again with a wider halo. Either way the
  // mesh is the single process's.
  test::TempDir dir("mpi-strays");
  const std::vector<Vec3> points = test::with_strays(test::sphere_uniform(24000, 1.0, {}, 61), 300, 4, 62);
  test::write_xyz(dir / "in.xyz", points);
  for (const std::string cells : {"32", "1"}) {
    const auto args = [&](const std::string& out) {
      std::vector<std::string> a = decimated(dir / "in.xyz", dir / out, points.size());
      a.insert(a.end(), {"--set", "outliers.method=none", "--set", "denoise.method=none", "--set",
                         "grid.points_per_cell=" + cells});
      return a;
    };
    const auto one = test::run_cli(args(cells + "-one.ply"));
    ASSERT_EQ(one.status, 0) << one.err;
    const std::string expected = test::read_text(dir / (cells + "-one.ply"));
    for (const int ranks : {2, 3}) {
      const std::string out = cells + "-" + std::to_string(ranks) + ".ply";
      const auto r = run_mpi(ranks, args(out));
      ASSERT_EQ(r.status, 0) << r.err;
      EXPECT_TRUE(has(r.err, "asked of every rank")) << cells << ": " << r.err;
      EXPECT_EQ(has(r.err, "sending the level again"), cells == "1") << cells << ": " << r.err;
      EXPECT_TRUE(test::read_text(dir / out) == expected) << cells << " points per cell on " << ranks << " ranks differs";
    }
  }
}

TEST(MpiDenoise, EveryDenoisingIterationRunsOnEveryRankAndTheMeshIsTheSingleProcesss) {
  // A noisy sphere: the automatic analysis finds it noisy and jet-denoises it, iteration
  // after iteration over the ranks (and the normal method's fixed iterations too); then it
  // is decimated over them. The mesh is the single process's byte for byte, and the points
  // the halo cannot prove are few and moved on rank 0; with cells of about two points
  // (grid.points_per_cell = 2) most neighbourhoods reach beyond the halo, and rank 0 moves
  // those itself.
  test::TempDir dir("mpi-denoise");
  const std::vector<Vec3> points = test::with_noise(test::sphere_uniform(24000, 1.0, {}, 81), 0.006, 82);
  test::write_xyz(dir / "in.xyz", points);
  for (const auto& [method, cells] : {std::pair{"auto", "32"}, std::pair{"normal", "32"}, std::pair{"normal", "2"}}) {
    const auto args = [&](const std::string& out) {
      std::vector<std::string> a = decimated(dir / "in.xyz", dir / (out + ".ply"), points.size());
      a.insert(a.end(), {"--set", std::string("denoise.method=") + method, "--set",
                         std::string("grid.points_per_cell=") + cells});
      return a;
    };
    const std::string name = std::string(method) + cells;
    const auto one = test::run_cli(args(name + "-one"));
    ASSERT_EQ(one.status, 0) << one.err;
    const std::string expected = test::read_text(dir / (name + "-one.ply"));
    const Mesh mesh = read_mesh(dir / (name + "-one.ply"));
    EXPECT_EQ(analyze_topology(mesh).genus(), 0) << name;
    for (const int ranks : {2, 3}) {
      const std::string out = name + "-" + std::to_string(ranks);
      const auto r = run_mpi(ranks, args(out));
      ASSERT_EQ(r.status, 0) << r.err;
      EXPECT_TRUE(test::read_text(dir / (out + ".ply")) == expected) << name << " on " << ranks << " ranks differs";
      const nlohmann::json report = nlohmann::json::parse(test::read_text(dir / (out + ".ply.json")));
      const nlohmann::json* outliers = nullptr;
      for (const auto& st : report["stages"])
        if (st["name"] == "outliers") outliers = &st;
      ASSERT_NE(outliers, nullptr) << name;
      // No point removed: the first iteration starts from the ranks' parts of the grid.
      EXPECT_EQ(has(r.err, "the first iteration from the ranks' parts"), (*outliers)["removed"].get<double>() == 0)
          << name << ": " << r.err;
      const nlohmann::json* denoise = nullptr;
      for (const auto& st : report["stages"])
        if (st["name"] == "denoise") denoise = &st;
      ASSERT_NE(denoise, nullptr) << name;
      ASSERT_EQ((*denoise)["ranks"].get<double>(), ranks) << *denoise;
      for (int k = 0; k < ranks; ++k) {
        const std::string rank = "rank" + std::to_string(k) + "_";
        EXPECT_GT((*denoise)[rank + "seconds"].get<double>(), 0);
        EXPECT_GT((*denoise)[rank + "peak_private_bytes"].get<double>(), 0);
        EXPECT_GT((*denoise)[rank + "bytes_sent"].get<double>(), 0) << "every rank sends its points' moves";
      }
      const double on_rank0 = (*denoise)["moved_on_rank0"].get<double>();  // over both iterations
      if (std::string(cells) == "32") {
        EXPECT_LT(on_rank0, 0.05 * static_cast<double>(points.size())) << *denoise;
      } else {
        EXPECT_GT(on_rank0, 0.5 * static_cast<double>(points.size())) << *denoise;
      }
    }
  }
}

TEST(MpiTiles, ATilesetsTilesAreEncodedOnEveryRankAndAreTheSingleProcessFilesByteForByte) {
  // A decimated input replayed into a tileset of small tiles, as a stream (the staged
  // tileset) and in memory: under mpirun every rank encodes a share of every batch of tiles
  // and rank 0 writes them; the tileset is the single process's file for file, byte for
  // byte, and the surface is whole.
  test::TempDir dir("mpi-tiles");
  const std::vector<Vec3> points = test::torus(24000, 1.0, 0.35, 71);
  test::write_xyz(dir / "in.xyz", points);
  for (const std::string stream : {"on", "off"}) {
    const auto args = [&](const std::string& out) {
      std::vector<std::string> a = decimated(dir / "in.xyz", dir / (out + ".drc"), points.size());
      a.insert(a.end(), {"--set", "output.tiles=true", "--set", "output.tile_max_faces=2000", "--set",
                         "decimate.stream_replay=" + stream});
      return a;
    };
    const auto one = test::run_cli(args("one" + stream));
    ASSERT_EQ(one.status, 0) << one.err;
    const auto expected = files_under(dir / ("one" + stream));
    ASSERT_GT(expected.size(), 20u) << "tiles of 2000 faces";
    const Mesh mesh = read_tileset(dir / ("one" + stream));
    EXPECT_EQ(mesh.vertices.size(), points.size()) << "every point is a vertex";
    EXPECT_EQ(analyze_topology(mesh).genus(), 1);
    for (const int ranks : {2, 3}) {
      const std::string out = "ranks" + std::to_string(ranks) + stream;
      const auto r = run_mpi(ranks, args(out));
      ASSERT_EQ(r.status, 0) << r.err;
      const auto files = files_under(dir / out);
      EXPECT_EQ(files.size(), expected.size()) << ranks << " ranks";
      for (const auto& [name, bytes] : expected) {
        const auto it = files.find(name);
        ASSERT_NE(it, files.end()) << name << " on " << ranks << " ranks";
        EXPECT_TRUE(it->second == bytes) << name << " differs on " << ranks << " ranks, streamed replay " << stream;
      }
      const nlohmann::json report = nlohmann::json::parse(test::read_text(dir / (out + ".drc.json")));
      const nlohmann::json* write = nullptr;
      for (const auto& st : report["stages"])
        if (st["name"] == "write") write = &st;
      ASSERT_NE(write, nullptr);
      ASSERT_EQ((*write)["ranks"].get<double>(), ranks) << *write;
      double tiles = 0;
      for (int k = 0; k < ranks; ++k) {
        const std::string rank = "rank" + std::to_string(k) + "_";
        const double mine = (*write)[rank + "tiles"].get<double>();
        EXPECT_GT(mine, 0) << "rank " << k << " encoded tiles";
        EXPECT_GT((*write)[rank + "bytes_sent"].get<double>(), 0) << "rank " << k << " sent meshes or tiles";
        EXPECT_GT((*write)[rank + "peak_private_bytes"].get<double>(), 0) << "rank " << k;
        tiles += mine;
      }
      EXPECT_EQ(tiles, (*write)["tiles"].get<double>()) << "every tile encoded once";
    }
  }
}

TEST(MpiDecimation, ARankThatFailsStopsTheJobWithItsErrorAndLeavesNothing) {
  // Rank 1's work directory cannot be made (a file is in its place): the job fails with
  // the error naming it, no rank waits forever, and neither the output nor a temporary
  // nor rank 0's work directory is left.
  test::TempDir dir("mpi-fail");
  const std::vector<Vec3> points = test::sphere_uniform(20000, 1.0, {}, 41);
  test::write_xyz(dir / "in.xyz", points);
  std::vector<std::string> args = decimated(dir / "in.xyz", dir / "out.ply", points.size());
  args.insert(args.end(), {"--workdir", (dir / "work").string()});
  test::write_text(dir / "work.rank-1", "in the way\n");
  const auto r = run_mpi(2, args);
  EXPECT_NE(r.status, 0) << r.err;
  EXPECT_TRUE(has(r.err, "work.rank-1")) << r.err;
  EXPECT_EQ(test::dir_entries(dir.path()), (std::vector<std::string>{"in.xyz", "work.rank-1"}));
}

TEST(MpiDecimation, ARankKilledInTheDecimationStopsTheJobAndARerunGivesTheSameMesh) {
  // Rank 1 dies (SIGKILL) while every rank is inside the decimation: mpirun stops rank 0,
  // whose SIGTERM cleanup leaves no output, no temporary and no work directory of its own;
  // only the killed rank's stale directory stays, and a rerun takes it over and writes the
  // single process's mesh.
  test::TempDir dir("mpi-kill-decimation");
  const std::vector<Vec3> points = test::sphere_uniform(20000, 1.0, {}, 51);
  test::write_xyz(dir / "in.xyz", points);
  std::vector<std::string> args = decimated(dir / "in.xyz", dir / "one.ply", points.size());
  ASSERT_EQ(test::run_cli(args).status, 0);
  args[2] = (dir / "out.ply").string();
  args[8] = (dir / "out.ply.json").string();
  args.insert(args.end(), {"--workdir", (dir / "work").string()});
  int status = 0;
  ASSERT_NO_FATAL_FAILURE(
      kill_rank_one(args, "CRUST_DEBUG_PAUSE_IN_DECIMATION_MS=30000", dir / "work.rank-1", "rank-level/points.bin", dir / "killed.log", status));
  EXPECT_NE(status, 0);
  const std::string log = test::read_text(dir / "killed.log");
  EXPECT_TRUE(has(log, "stopped by SIGTERM")) << log;
  EXPECT_EQ(test::dir_entries(dir.path()),
            (std::vector<std::string>{"in.xyz", "killed.log", "one.ply", "one.ply.json", "work.rank-1"})) << log;

  const auto again = run_mpi(2, args);
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_TRUE(test::read_text(dir / "one.ply") == test::read_text(dir / "out.ply"));
}

}  // namespace
}  // namespace crust
