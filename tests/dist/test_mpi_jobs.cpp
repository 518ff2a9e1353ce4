// crust under mpirun (label mpi, built when CMake found MPI): a job's inputs spread over the
// ranks give the same meshes as one process, rank 0 reports every rank's items and figures,
// a failing input fails alone, and the commands that are not spread run on rank 0 only.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <csignal>
#include <set>
#include <sys/wait.h>
#include <unistd.h>

#include "crust/io/mesh_io.hpp"
#include "crust/mesh/mesh_topology.hpp"
#include "dist/mpi_support.hpp"
#include "support/cli.hpp"
#include "support/open_surfaces.hpp"
#include "support/surfaces.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

namespace fs = std::filesystem;

/// The pid a work directory's lock names ("pid N on HOST since ...").
pid_t lock_owner(const fs::path& workdir) {
  const std::string text = test::read_text(workdir / "crust.lock");
  return text.rfind("pid ", 0) == 0 ? static_cast<pid_t>(std::stol(text.substr(4))) : -1;
}

/// Four inputs of different sizes: a sphere, a torus, an open hemisphere, a second sphere.
struct Job {
  test::TempDir dir{"mpi-job"};
  Job() {
    test::write_xyz(dir / "a_sphere.xyz", test::sphere_uniform(1500, 1.0, {}, 3));
    test::write_xyz(dir / "b_torus.xyz", test::torus(3000, 1.0, 0.35, 4));
    test::write_xyz(dir / "c_hemisphere.xyz", test::hemisphere(1200, 5));
    test::write_xyz(dir / "d_sphere.xyz", test::sphere_uniform(900, 2.0, {5, 0, 0}, 6));
    write("job.toml", "out");
  }
  void write(const std::string& name, const std::string& out) const {
    test::write_text(dir / name, "inputs = \"*.xyz\"\noutput = \"" + out + "/{stem}.ply\"\n[run]\nthreads = 1\n");
  }
  std::vector<std::string> stems() const { return {"a_sphere", "b_torus", "c_hemisphere", "d_sphere"}; }
};

nlohmann::json run_json(const fs::path& dir) { return nlohmann::json::parse(test::read_text(dir / "crust-run.json")); }

TEST(Mpi, AJobOnTwoAndThreeRanksWritesTheSameMeshesAsOneProcess) {
  Job job;
  const auto one = test::run_cli({"run", (job.dir / "job.toml").string()});
  ASSERT_EQ(one.status, 0) << one.err;
  for (const int ranks : {2, 3}) {
    const std::string out = "out" + std::to_string(ranks);
    job.write("job" + std::to_string(ranks) + ".toml", out);
    const auto r = run_mpi(ranks, {"run", (job.dir / ("job" + std::to_string(ranks) + ".toml")).string()});
    ASSERT_EQ(r.status, 0) << r.err;
    for (const std::string& stem : job.stems()) {
      const std::string a = test::read_text(job.dir / "out" / (stem + ".ply"));
      ASSERT_FALSE(a.empty()) << stem;
      EXPECT_EQ(a, test::read_text(job.dir / out / (stem + ".ply"))) << stem << " on " << ranks << " ranks";
    }
    // The meshes are right, not only equal: closed spheres and torus, one boundary loop on the hemisphere.
    EXPECT_EQ(analyze_topology(read_mesh(job.dir / out / "b_torus.ply")).genus(), 1);
    EXPECT_EQ(analyze_topology(read_mesh(job.dir / out / "c_hemisphere.ply")).boundary_loops, 1u);
    // Rank 0 reports every item once, with the rank that ran it, and one row per rank.
    const nlohmann::json run = run_json(job.dir / out);
    ASSERT_EQ(run["items"].size(), 4u);
    std::set<int> ranks_used;
    double points = 0;
    for (const auto& item : run["items"]) {
      EXPECT_EQ(item["status"], "ok");
      ranks_used.insert(item["rank"].get<int>());
      points += item["points"].get<double>();
    }
    EXPECT_EQ(ranks_used.size(), static_cast<std::size_t>(ranks)) << "every rank got an input";
    ASSERT_EQ(run["ranks"].size(), static_cast<std::size_t>(ranks));
    double rank_points = 0, rank_items = 0;
    for (const auto& rank : run["ranks"]) {
      rank_points += rank["points"].get<double>(), rank_items += rank["items"].get<double>();
      // Rank 0 keeps its part; every other rank sent its rows, each with its item's report.
      if (rank["rank"] == 0) {
        EXPECT_EQ(rank["bytes_sent"], 0);
      } else {
        EXPECT_GT(rank["bytes_sent"].get<double>(), 1000.0 * rank["items"].get<double>());
      }
    }
    EXPECT_EQ(rank_items, 4);
    EXPECT_EQ(rank_points, points);
    EXPECT_EQ(points, 1500 + 3000 + 1200 + 900);
    EXPECT_TRUE(has(r.err, "[rank 1]")) << "the ranks tag their lines";
    EXPECT_TRUE(has(r.err, "4 inputs over " + std::to_string(ranks) + " ranks")) << r.err;
  }
}

TEST(Mpi, AFailingInputFailsAloneOnItsRankAndTheJobExitsNonZero) {
  Job job;
  test::write_text(job.dir / "e_corrupt.xyz", "1 2 3\n4 5 six\n");
  const auto r = run_mpi(2, {"run", (job.dir / "job.toml").string()});
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_TRUE(has(r.err, "e_corrupt.xyz")) << r.err;
  EXPECT_TRUE(has(r.err, "FAILED")) << r.err;
  // The other inputs are done, the corrupt one left nothing, and no temporary is left.
  EXPECT_EQ(test::dir_entries(job.dir / "out"),
            (std::vector<std::string>{"a_sphere.ply", "b_torus.ply", "c_hemisphere.ply", "crust-run.json", "d_sphere.ply",
                                      "report.html"}));
  const nlohmann::json run = run_json(job.dir / "out");
  int failed = 0;
  for (const auto& item : run["items"]) failed += item["status"] == "FAILED";
  EXPECT_EQ(failed, 1);
}

TEST(Mpi, ARankKilledStopsTheOthersCleanlyAndTheJobResumes) {
  test::TempDir dir("mpi-kill");
  test::write_xyz(dir / "a.xyz", test::sphere_uniform(150000, 1.0, {}, 7));
  test::write_xyz(dir / "b.xyz", test::torus(150000, 1.0, 0.35, 8));
  test::write_text(dir / "one.toml", "inputs = \"*.xyz\"\noutput = \"one/{stem}.ply\"\n[run]\nthreads = 1\n");
  test::write_text(dir / "job.toml", "inputs = \"*.xyz\"\noutput = \"out/{stem}.ply\"\n[run]\nthreads = 1\n");
  ASSERT_EQ(test::run_cli({"run", (dir / "one.toml").string()}).status, 0);

  const int mpirun = start_mpi(2, {"run", (dir / "job.toml").string()}, dir / "killed.log");
  ASSERT_TRUE(test::wait_for_path(dir / "out/a.crust-work/crust.lock", 60));
  ASSERT_TRUE(test::wait_for_path(dir / "out/b.crust-work/crust.lock", 60));
  const pid_t victim = lock_owner(dir / "out/a.crust-work");
  ASSERT_GT(victim, 0) << test::read_text(dir / "out/a.crust-work/crust.lock");
  ::kill(victim, SIGKILL);
  EXPECT_NE(test::wait_cli(mpirun), 0) << "mpirun reports the dead rank";
  // The other rank was stopped by mpirun's SIGTERM and removed its temporaries: only the
  // killed rank's stale temporary and the work directories (the killed one's to resume from).
  const std::string log = test::read_text(dir / "killed.log");
  for (const std::string& name : test::dir_entries(dir / "out")) {
    EXPECT_TRUE(name == "a.crust-work" || name == "b.crust-work" || name.rfind(".a.ply.tmp-", 0) == 0) << name << "\n" << log;
  }
  EXPECT_TRUE(has(log, "stopped by SIGTERM")) << log;

  const auto again = run_mpi(2, {"run", (dir / "job.toml").string()});
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_TRUE(has(again.err, "resuming from it")) << again.err;
  for (const std::string stem : {"a", "b"})
    EXPECT_EQ(test::read_text(dir / "one" / (stem + ".ply")), test::read_text(dir / "out" / (stem + ".ply"))) << stem;
  for (const std::string& name : test::dir_entries(dir / "out")) EXPECT_EQ(name.find(".tmp-"), std::string::npos) << name;
}

/// The stage `name` of an item's report in crust-run.json (null when it has none).
nlohmann::json stage_of(const nlohmann::json& item, const std::string& name) {
  for (const auto& stage : item["report"]["stages"])
    if (stage["name"] == name) return stage;
  return nullptr;
}

TEST(Mpi, AJobsInputsTooBigForOneRankAreSharedByAllRanksAndTheRestSpread) {
  // Two inputs of more points than decimate.target_points (decimated: every rank takes part),
  // two within it (one rank each): the same meshes as one process.
  test::TempDir dir("mpi-shared-job");
  test::write_xyz(dir / "a_torus.xyz", test::torus(16000, 1.0, 0.35, 31));
  test::write_xyz(dir / "b_sphere.xyz", test::sphere_uniform(12000, 1.0, {}, 32));
  test::write_xyz(dir / "c_hemisphere.xyz", test::hemisphere(1500, 33));
  test::write_xyz(dir / "d_sphere.xyz", test::sphere_uniform(1200, 2.0, {5, 0, 0}, 34));
  const auto job = [&](const std::string& out) {
    const fs::path file = dir / (out + ".toml");
    test::write_text(file, "inputs = \"*.xyz\"\noutput = \"" + out + "/{stem}.ply\"\n[run]\nthreads = 1\n"
                           "[decimate]\ntarget_points = 4000\nreplay_on_ranks = false\n");
    return file.string();
  };
  const auto one = test::run_cli({"run", job("one")});
  ASSERT_EQ(one.status, 0) << one.err;
  for (const int ranks : {2, 3}) {
    const std::string out = "ranks" + std::to_string(ranks);
    const auto r = run_mpi(ranks, {"run", job(out)});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(has(r.err, "2 inputs over " + std::to_string(ranks) + " ranks")) << r.err;
    EXPECT_TRUE(has(r.err, "2 inputs of more than about 4000 points shared by all ranks")) << r.err;
    for (const std::string stem : {"a_torus", "b_sphere", "c_hemisphere", "d_sphere"}) {
      const std::string expected = test::read_text(dir / "one" / (stem + ".ply"));
      ASSERT_FALSE(expected.empty()) << stem;
      EXPECT_TRUE(expected == test::read_text(dir / out / (stem + ".ply"))) << stem << " on " << ranks << " ranks";
    }
    const Mesh torus = read_mesh(dir / out / "a_torus.ply");
    EXPECT_EQ(torus.vertices.size(), 16000u) << "every point of the decimated input is a vertex";
    EXPECT_EQ(analyze_topology(torus).genus(), 1);
    const nlohmann::json run = run_json(dir / out);
    ASSERT_EQ(run["items"].size(), 4u);
    for (const auto& item : run["items"]) {
      ASSERT_EQ(item["status"], "ok") << item;
      const std::string stem = fs::path(item["input"].get<std::string>()).stem().string();
      const double input_points = stem == "a_torus" ? 16000 : stem == "b_sphere" ? 12000 : 0;
      const bool big = input_points > 0;
      const nlohmann::json decimate = stage_of(item, "decimate");
      if (!big) {
        EXPECT_TRUE(decimate.is_null()) << item["input"];
        continue;
      }
      EXPECT_EQ(item["rank"], 0) << "rank 0 runs a shared input";
      ASSERT_FALSE(decimate.is_null()) << item["input"];
      ASSERT_EQ(decimate["ranks"].get<double>(), ranks) << item["input"];
      double owned = 0;
      for (int k = 0; k < ranks; ++k) {
        const double points = decimate["rank" + std::to_string(k) + "_points"].get<double>();
        EXPECT_GT(points, 0) << item["input"] << ": rank " << k;
        owned += points;
      }
      EXPECT_EQ(owned, input_points) << item["input"] << ": every point owned once";
    }
    for (const std::string& name : test::dir_entries(dir / out)) EXPECT_EQ(name.find(".rank-"), std::string::npos) << name;
  }
}

TEST(Mpi, ARankFailingInASharedInputStopsTheJobWithItsErrorAndLeavesNoOutput) {
  // Rank 1's work directory for the shared input cannot be made (a file is in its place):
  // rank 0 waits in the shared decimation, so the job stops as a whole, naming the problem.
  test::TempDir dir("mpi-shared-fail");
  test::write_xyz(dir / "a.xyz", test::sphere_uniform(12000, 1.0, {}, 35));
  test::write_text(dir / "job.toml", "inputs = \"a.xyz\"\noutput = \"out/{stem}.ply\"\n[run]\nthreads = 1\n"
                                     "workdir = \"work\"\n[decimate]\ntarget_points = 3000\n");
  test::write_text(dir / "work.rank-1", "in the way\n");
  const auto r = run_mpi(2, {"run", (dir / "job.toml").string()});
  EXPECT_NE(r.status, 0) << r.err;
  EXPECT_TRUE(has(r.err, "work.rank-1")) << r.err;
  EXPECT_TRUE(has(r.err, "stopping every rank")) << r.err;
  std::error_code ec;
  for (const std::string& name : test::dir_entries(dir / "out")) ADD_FAILURE() << "left behind: " << name;
  EXPECT_FALSE(fs::exists(dir / "work", ec)) << "rank 0's work directory is removed";
}

TEST(Mpi, ReconstructWithNothingToDecimateReconstructsOnRankZeroAndTheOthersOnlyReadTheGridSilently) {
  // An input within the budget is not decimated: the ranks read it into the grid, rank 0
  // reconstructs it alone, the other ranks are released at the end and exit 0 without a
  // line (tests/dist/test_mpi_decimation.cpp has the inputs that are decimated over the ranks).
  Job job;
  const auto in = (job.dir / "b_torus.xyz").string();
  ASSERT_EQ(test::run_cli({"reconstruct", in, (job.dir / "one.ply").string(), "-t", "1"}).status, 0);
  const auto r = run_mpi(2, {"reconstruct", in, (job.dir / "two.ply").string(), "-t", "1"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(test::read_text(job.dir / "one.ply"), test::read_text(job.dir / "two.ply"));
  EXPECT_FALSE(has(r.err, "[rank 1] ")) << "the other ranks do nothing: " << r.err;
  EXPECT_FALSE(has(r.err, "decimation over")) << r.err;
  EXPECT_TRUE(has(r.err, "grid over 2 ranks")) << r.err;
}

TEST(Mpi, WithoutALauncherCrustRunsAsOneProcess) {
  // The same binary started directly: no rank tags, no rank table, nothing of MPI in the report.
  Job job;
  const auto r = test::run_cli({"run", (job.dir / "job.toml").string()});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(has(r.err, "[rank")) << r.err;
  EXPECT_FALSE(run_json(job.dir / "out").contains("ranks"));
}

}  // namespace
}  // namespace crust
