// The input grid over the ranks of an MPI job (build_grid_on_ranks): every rank reads its own
// share of the file, and the grid rank 0 gathers is the single process's (its records, their
// order and every cell's range), and so is the mesh byte for byte, for binary and ASCII PLY
// (non-finite records in the binary one), messy text, LAS,
// a format read by rank 0 alone (OFF), and the sampled occupancy census; every rank owned
// part of the cells of a format that is cut, and kept it as its part of the decimation's first
// level (rank 0 does not send its grid out again); a malformed line in another rank's share fails
// the job on rank 0 with the single process's message, leaving nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "crust/grid/disk_grid.hpp"
#include "dist/mpi_inputs.hpp"
#include "dist/mpi_support.hpp"
#include "support/cli.hpp"
#include "support/las_file.hpp"
#include "support/surfaces.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

namespace fs = std::filesystem;

using test::ascii_ply;
using test::binary_ply;
using test::las_file;
using test::messy_text;
using test::off_file;

/// A reconstruction decimated to a quarter that keeps its work directory (the grid's files
/// stay in it); rank 0 replays alone, so that the mesh is the single process's bytes.
std::vector<std::string> kept(const fs::path& in, const fs::path& out, const fs::path& work,
                              const std::vector<std::string>& extra) {
  std::vector<std::string> args{"reconstruct", in.string(), out.string(), "-t", "1", "--workdir", work.string(),
                                "--set", "run.keep_workdir=true", "--set", "decimate.replay_on_ranks=false",
                                "--set", "decimate.target_points=4000", "--report", out.string() + ".json"};
  for (const std::string& e : extra) args.insert(args.end(), {"--set", e});
  return args;
}

/// The grids in `a` and `b` are the same: geometry, records (positions and file indices; the
/// records' padding bytes are not written deterministically) and every cell's range.
void expect_same_grid(const fs::path& a, const fs::path& b, const std::string& what) {
  const DiskGrid one = DiskGrid::open(a), two = DiskGrid::open(b);
  ASSERT_EQ(one.size(), two.size()) << what;
  EXPECT_EQ(one.cell_count(), two.cell_count()) << what;
  EXPECT_EQ(one.cell_size(), two.cell_size()) << what;
  EXPECT_EQ(one.dims(), two.dims()) << what;
  EXPECT_EQ(one.origin(), two.origin()) << what;
  std::size_t differing = 0, cells_differing = 0;
  for (std::size_t i = 0; i < one.size(); ++i) {
    const GridRecord &r = one.record(i), &s = two.record(i);
    differing += r.x != s.x || r.y != s.y || r.z != s.z || r.index != s.index;
    const auto c = one.geometry().cell_of(r.position() - one.origin());
    const auto p = one.cell(c[0], c[1], c[2]), q = two.cell(c[0], c[1], c[2]);
    cells_differing += p.data() - one.records().data() != q.data() - two.records().data() || p.size() != q.size();
  }
  EXPECT_EQ(differing, 0u) << what << ": records differ";
  EXPECT_EQ(cells_differing, 0u) << what << ": cells differ";
}

const nlohmann::json& grid_stage(const nlohmann::json& report) {
  for (const auto& st : report["stages"])
    if (st["name"] == "grid") return st;
  throw std::runtime_error("no grid stage");
}

struct Input {
  std::string name;
  std::string bytes;
  bool cut;                       // read in shares (else rank 0 reads it whole)
  std::vector<std::string> extra;  // --set
};

TEST(MpiGrid, EveryRankReadsItsShareAndTheGridAndTheMeshAreTheSingleProcesss) {
  test::TempDir dir("mpi-grid");
  const std::vector<Vec3> sphere = test::sphere_uniform(16000, 1.0, {}, 31);
  const std::vector<Input> inputs = {
      {"sphere.ply", binary_ply(sphere), true, {}},
      {"sphere.xyz", messy_text(sphere), true, {}},
      {"sphere.las", las_file(sphere), true, {}},
      {"ascii.ply", ascii_ply(sphere), true, {}},
      {"sampled.xyz", messy_text(sphere), true, {"grid.sample_above=1000"}},  // the census of a sample
      {"sphere.off", off_file(sphere), false, {}},
  };
  for (const Input& input : inputs) {
    const fs::path in = dir / input.name;
    test::write_text(in, input.bytes);
    const auto one = test::run_cli(kept(in, dir / (input.name + "-one.ply"), dir / (input.name + "-one"), input.extra));
    ASSERT_EQ(one.status, 0) << one.err;
    const double points = static_cast<double>(DiskGrid::open(dir / (input.name + "-one")).size());
    ASSERT_GT(points, 0) << input.name;
    for (const int ranks : {2, 3}) {
      const std::string tag = input.name + "-" + std::to_string(ranks);
      const auto r = run_mpi(ranks, kept(in, dir / (tag + ".ply"), dir / tag, input.extra));
      ASSERT_EQ(r.status, 0) << r.err;
      EXPECT_TRUE(has(r.err, "grid over " + std::to_string(ranks) + " ranks")) << r.err;
      // A clean sphere keeps every point: the decimation starts from the ranks' parts.
      EXPECT_TRUE(has(r.err, "the decimation's first level from the ranks' parts")) << r.err;
      expect_same_grid(dir / (input.name + "-one"), dir / tag, tag);
      EXPECT_TRUE(test::read_text(dir / (tag + ".ply")) == test::read_text(dir / (input.name + "-one.ply"))) << tag;
      const nlohmann::json report = nlohmann::json::parse(test::read_text(dir / (tag + ".ply.json")));
      const nlohmann::json& stage = grid_stage(report);
      ASSERT_EQ(stage["ranks"].get<double>(), ranks) << tag;
      double owned = 0;
      for (int k = 0; k < ranks; ++k) {
        const double mine = stage["rank" + std::to_string(k) + "_points"].get<double>();
        owned += mine;
        if (input.cut) {
          EXPECT_GT(mine, 0.5 * points / ranks) << tag << ": rank " << k << " owns cells";
        }
      }
      EXPECT_EQ(owned, points) << tag << ": every record owned once";
      EXPECT_EQ(stage["points_in_file"].get<double>(), static_cast<double>(sphere.size())) << tag;
    }
  }
}

const nlohmann::json* stage_named(const nlohmann::json& report, const std::string& name) {
  for (const auto& st : report["stages"])
    if (st["name"] == name) return &st;
  return nullptr;
}

TEST(MpiOutliers, TheLocalOutliersCandidatesAreFoundOnEveryRankAndTheMeshIsTheSingleProcesss) {
  // A sphere with points scattered around it (the automatic outlier removal takes them): every
  // rank bounds the cells of its part of the grid, rank 0 evaluates the candidates. The same
  // points go and the mesh is the single process's; the grid changed, so the decimation's
  // first level comes from rank 0's new grid. A clean sphere (nothing removed) keeps the parts.
  test::TempDir dir("mpi-outliers");
  const std::vector<Vec3> points = test::with_strays(test::sphere_uniform(20000, 1.0, {}, 71), 150, 3, 72);
  test::write_xyz(dir / "strays.xyz", points);
  test::write_xyz(dir / "clean.xyz", test::sphere_uniform(20000, 1.0, {}, 73));
  for (const std::string stem : {"strays", "clean"}) {
    const fs::path in = dir / (stem + ".xyz");
    const auto one = test::run_cli(kept(in, dir / (stem + "-one.ply"), dir / (stem + "-one"), {}));
    ASSERT_EQ(one.status, 0) << one.err;
    const nlohmann::json one_report = nlohmann::json::parse(test::read_text(dir / (stem + "-one.ply.json")));
    const double removed = (*stage_named(one_report, "outliers"))["removed"].get<double>();
    EXPECT_EQ(removed > 100, stem == "strays") << removed;
    for (const int ranks : {2, 3}) {
      const std::string tag = stem + "-" + std::to_string(ranks);
      const auto r = run_mpi(ranks, kept(in, dir / (tag + ".ply"), dir / tag, {}));
      ASSERT_EQ(r.status, 0) << r.err;
      EXPECT_TRUE(test::read_text(dir / (tag + ".ply")) == test::read_text(dir / (stem + "-one.ply"))) << tag;
      const nlohmann::json report = nlohmann::json::parse(test::read_text(dir / (tag + ".ply.json")));
      const nlohmann::json& outliers = *stage_named(report, "outliers");
      EXPECT_EQ(outliers["removed"].get<double>(), removed) << tag;
      ASSERT_TRUE(outliers.contains("ranks")) << tag << ": the candidates were found over the ranks";
      EXPECT_EQ(outliers["ranks"].get<double>(), ranks) << tag;
      double bounded = 0;
      for (int k = 0; k < ranks; ++k) bounded += outliers["rank" + std::to_string(k) + "_points"].get<double>();
      EXPECT_EQ(bounded, static_cast<double>(stem == "strays" ? points.size() : 20000)) << tag << ": every record once";
      EXPECT_EQ(has(r.err, "the decimation's first level from the ranks' parts"), stem == "clean") << tag << r.err;
    }
  }
}

TEST(MpiGrid, AMalformedLineInAnotherRanksShareFailsOnRankZeroWithTheSingleProcessError) {
  test::TempDir dir("mpi-grid-bad");
  std::string text = messy_text(test::sphere_uniform(12000, 1.0, {}, 32));
  text += "0.5 0.5 not-a-number\n";  // in the last rank's share
  text += messy_text(test::sphere_uniform(100, 1.0, {}, 33));
  test::write_text(dir / "bad.xyz", text);
  const auto one = test::run_cli({"reconstruct", (dir / "bad.xyz").string(), (dir / "one.ply").string()});
  ASSERT_NE(one.status, 0);
  const std::size_t at = one.err.find("bad.xyz: line ");
  ASSERT_NE(at, std::string::npos) << one.err;
  const std::string message = one.err.substr(at, one.err.find('\n', at) - at);
  const auto r = run_mpi(3, {"reconstruct", (dir / "bad.xyz").string(), (dir / "out.ply").string()});
  EXPECT_EQ(r.status, one.status) << r.err;
  EXPECT_TRUE(has(r.err, message)) << message << "\n" << r.err;
  EXPECT_EQ(test::dir_entries(dir.path()), (std::vector<std::string>{"bad.xyz"}));
}

/// The lines of `log` that hold `text`.
std::size_t lines_with(const std::string& log, const std::string& text) {
  std::size_t n = 0;
  for (std::size_t at = log.find(text); at != std::string::npos; at = log.find(text, at + 1)) ++n;
  return n;
}

TEST(MpiGrid, TheWholeFilesWarningsAreGivenOnceAsOneProcessGivesThem) {
  // What only the whole file shows: data after the records a PLY header declares (the last
  // share sees it), and a .pts count line against the file's count (the shares' records
  // summed on rank 0). One process and 3 ranks give the same warning, once.
  test::TempDir dir("mpi-grid-warnings");
  const std::vector<Vec3> pts = test::sphere_uniform(12000, 1.0, {}, 61);
  std::string binary = test::binary_ply(pts);
  const std::string declared = "element vertex " + std::to_string(pts.size());
  binary.replace(binary.find(declared), declared.size(), "element vertex " + std::to_string(pts.size() - 50));
  std::string ascii = test::ascii_ply(pts);
  ascii.replace(ascii.find(declared), declared.size(), "element vertex " + std::to_string(pts.size() - 50));
  std::string counted = "# a scan\n11000\n";
  for (const Vec3& p : pts) counted += std::to_string(p.x) + " " + std::to_string(p.y) + " " + std::to_string(p.z) + "\n";
  const std::vector<std::pair<std::string, std::string>> inputs = {
      {"binary.ply", binary}, {"ascii.ply", ascii}, {"counted.pts", counted}};
  for (const auto& [name, bytes] : inputs) {
    SCOPED_TRACE(name);
    test::write_text(dir / name, bytes);
    const std::vector<std::string> a{"reconstruct", (dir / name).string(), (dir / (name + ".out.ply")).string(), "-t",
                                     "1", "--set", "decimate.target_points=3000"};
    const auto one = test::run_cli(a);
    ASSERT_EQ(one.status, 0) << one.err;
    const std::size_t at = one.err.find(name + ": the ");
    ASSERT_NE(at, std::string::npos) << "one process warns: " << one.err;
    const std::string warning = one.err.substr(at, one.err.find('\n', at) - at);
    EXPECT_EQ(lines_with(one.err, warning), 1u) << one.err;
    const auto r = run_mpi(3, a);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(lines_with(r.err, warning), 1u) << warning << "\n" << r.err;
  }
}

}  // namespace
}  // namespace crust
