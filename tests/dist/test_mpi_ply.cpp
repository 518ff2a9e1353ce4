// A .ply output written by the ranks (output.write_on_ranks, shared_ply.cpp): with the replay
// over the ranks the parts stay where they were replayed, every rank restores its vertices'
// exact positions from the ranks that read their input records, and writes its own records
// at their place in the file; rank 0 writes the header and the border replay's records. The
// file is, byte for byte, what one process writes replaying in as many parts (and what rank
// 0 writes when the parts come to it): for text, binary PLY with non-finite records and OFF
// (read by rank 0 alone), on 2 and 3 ranks. Every vertex is an input point, bit for bit, and
// every input point a vertex. A rank that does not see the output directory has rank 0
// write its part; a rank failing to write stops the job with its error and leaves nothing.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "crust/io/point_io.hpp"
#include "dist/mpi_inputs.hpp"
#include "dist/mpi_support.hpp"
#include "support/cli.hpp"
#include "support/open_surfaces.hpp"
#include "support/surfaces.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> args(const fs::path& in, const fs::path& out, std::size_t points) {
  return {"reconstruct", in.string(), out.string(), "-t", "1", "--set",
          "decimate.target_points=" + std::to_string(points / 4), "--report", out.string() + ".json"};
}

std::vector<std::string> with(std::vector<std::string> a, const std::string& setting) {
  a.insert(a.end(), {"--set", setting});
  return a;
}

const nlohmann::json& stage_of(const nlohmann::json& report, const std::string& name) {
  for (const auto& st : report["stages"])
    if (st["name"] == name) return st;
  throw std::runtime_error("no stage " + name);
}

using Key = std::tuple<double, double, double>;

std::set<Key> keys_of(const std::vector<Vec3>& points) {
  std::set<Key> keys;
  for (const Vec3& p : points) keys.insert({p.x, p.y, p.z});
  return keys;
}

struct Input {
  std::string name;
  std::string bytes;
  std::vector<Vec3> finite;  // the input's finite points
};

std::vector<Vec3> finite_of_binary(const std::vector<Vec3>& pts) {  // binary_ply makes every 53rd from 9 NaN
  std::vector<Vec3> out;
  for (std::size_t i = 0; i < pts.size(); ++i)
    if (i % 53 != 9) out.push_back(pts[i]);
  return out;
}

TEST(MpiPly, EveryRankWritesItsPartAndTheFileIsTheOneProcessPartsByteForByte) {
  test::TempDir dir("mpi-ply");
  // Coordinates that are not floats, so that the exact positions are seen to come back.
  const std::vector<Vec3> sphere = test::sphere_uniform(30000, 1.2345678901, {1000.25, -20, 3}, 51);
  const std::vector<Vec3> torus = test::torus(30000, 1.0, 0.35, 52);
  const std::vector<Vec3> hemisphere = test::hemisphere(24000, 53);
  const std::vector<Input> inputs = {{"sphere.xyz", test::messy_text(sphere), sphere},
                                     {"torus.ply", test::binary_ply(torus), finite_of_binary(torus)},
                                     {"hemisphere.off", test::off_file(hemisphere), hemisphere}};
  for (const Input& input : inputs) {
    SCOPED_TRACE(input.name);
    const fs::path in = dir / input.name;
    test::write_text(in, input.bytes);
    const std::set<Key> points = keys_of(input.finite);
    for (const int ranks : {2, 3}) {
      SCOPED_TRACE(testing::Message() << ranks << " ranks");
      const std::string stem = input.name + "-" + std::to_string(ranks);
      const fs::path one = dir / (stem + "-one.ply"), out = dir / (stem + ".ply");
      const auto parts = test::run_cli(with(args(in, one, input.finite.size()),
                                            "run.debug_replay_parts=" + std::to_string(ranks)));
      ASSERT_EQ(parts.status, 0) << parts.err;
      const auto r = run_mpi(ranks, args(in, out, input.finite.size()));
      ASSERT_EQ(r.status, 0) << r.err;
      EXPECT_TRUE(has(r.err, "written by every rank, its own part (MPI-IO)")) << r.err;
      const std::string bytes = test::read_text(out);
      EXPECT_TRUE(bytes == test::read_text(one)) << "the ranks' file is not one process's in " << ranks << " parts";
      // Every vertex an input point, bit for bit, and every input point a vertex.
      const PointCloud vertices = read_points(out);
      EXPECT_EQ(vertices.positions.size(), input.finite.size());
      EXPECT_TRUE(keys_of(vertices.positions) == points) << "the vertices are not the input points";
      const nlohmann::json report = nlohmann::json::parse(test::read_text(out.string() + ".json"));
      const nlohmann::json& write = stage_of(report, "write");
      EXPECT_EQ(write["written_by_ranks"].get<double>(), 1.0) << write;
      EXPECT_EQ(write["bytes"].get<double>(), static_cast<double>(bytes.size()));
      double records = 0;
      for (int k = 0; k < ranks; ++k) {
        const double mine = write["rank" + std::to_string(k) + "_bytes"].get<double>();
        EXPECT_GT(mine, 0) << "rank " << k << " wrote nothing";
        records += mine;
      }
      EXPECT_EQ(records + static_cast<double>(bytes.find("end_header\n") + 11), static_cast<double>(bytes.size()))
          << "the ranks' records and the header are not the whole file";
      const nlohmann::json& positions = stage_of(report, "input_positions");
      ASSERT_EQ(positions["ranks"].get<double>(), ranks) << positions;
      double set = 0;
      for (int k = 0; k < ranks; ++k) set += positions["rank" + std::to_string(k) + "_vertices"].get<double>();
      EXPECT_EQ(set, static_cast<double>(input.finite.size())) << "every vertex is set once, by the rank holding it";
    }
  }
  // The parts gathered on rank 0 (output.write_on_ranks = false) are the same file.
  const fs::path in = dir / inputs[0].name, gathered = dir / "gathered.ply";
  const auto g = run_mpi(3, with(args(in, gathered, sphere.size()), "output.write_on_ranks=false"));
  ASSERT_EQ(g.status, 0) << g.err;
  EXPECT_FALSE(has(g.err, "its own part (MPI-IO)")) << g.err;
  EXPECT_TRUE(test::read_text(gathered) == test::read_text(dir / (inputs[0].name + "-3.ply")));
  for (const std::string& name : test::dir_entries(dir.path())) EXPECT_EQ(name.find(".rank-"), std::string::npos) << name;
}

/// `mpirun -n RANKS` with a test hook's environment variable set.
test::CliResult run_mpi_with(const std::string& name, const std::string& value, int ranks,
                             const std::vector<std::string>& a) {
  ::setenv(name.c_str(), value.c_str(), 1);
  const test::CliResult r = run_mpi(ranks, a);
  ::unsetenv(name.c_str());
  return r;
}

TEST(MpiPly, ARankThatDoesNotSeeTheOutputDirectoryHasRankZeroWriteItsPart) {
  test::TempDir dir("mpi-ply-unseen");
  const std::vector<Vec3> points = test::sphere_uniform(24000, 1.0, {}, 54);
  test::write_xyz(dir / "in.xyz", points);
  const auto one = test::run_cli(with(args(dir / "in.xyz", dir / "one.ply", points.size()), "run.debug_replay_parts=3"));
  ASSERT_EQ(one.status, 0) << one.err;
  const auto r = run_mpi_with("CRUST_DEBUG_OUTPUT_UNSEEN_BY_RANK", "2", 3, args(dir / "in.xyz", dir / "out.ply", points.size()));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(has(r.err, "1 of 3 ranks do not see this directory")) << r.err;
  EXPECT_TRUE(test::read_text(dir / "out.ply") == test::read_text(dir / "one.ply"));
  const nlohmann::json report = nlohmann::json::parse(test::read_text(dir / "out.ply.json"));
  const nlohmann::json& write = stage_of(report, "write");
  EXPECT_EQ(write["written_by_ranks"].get<double>(), 0.0) << write;
  for (const int k : {1, 2})  // their records went to rank 0
    EXPECT_GE(write["rank" + std::to_string(k) + "_bytes_sent"].get<double>(),
              write["rank" + std::to_string(k) + "_bytes"].get<double>()) << k;
}

TEST(MpiPly, ARankFailingToWriteStopsTheJobWithItsErrorAndLeavesNothing) {
  test::TempDir dir("mpi-ply-fail");
  const std::vector<Vec3> points = test::sphere_uniform(20000, 1.0, {}, 55);
  test::write_xyz(dir / "in.xyz", points);
  const auto r = run_mpi_with("CRUST_DEBUG_FAIL_WRITE_ON_RANK", "1", 2, args(dir / "in.xyz", dir / "out.ply", points.size()));
  EXPECT_NE(r.status, 0);
  EXPECT_TRUE(has(r.err, "writing failed (test hook)")) << r.err;
  EXPECT_EQ(test::dir_entries(dir.path()), std::vector<std::string>{"in.xyz"}) << "a failed job leaves nothing";
}

}  // namespace
}  // namespace crust
