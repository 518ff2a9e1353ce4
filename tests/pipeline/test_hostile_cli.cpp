// Smaller cases of issue 36 a new user or a hostile tester meets: a FIFO as input, output
// names near the 255-byte limit, a file-size limit (SIGXFSZ), stdout on a full device, a
// missing output directory, job outputs without a directory, `crust report -o` onto what it
// reads, an input name that would hide the HTML report, and one run's outputs all or none.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

#include "crust/io/mesh_io.hpp"
#include "support/cli.hpp"
#include "support/surfaces.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

namespace fs = std::filesystem;
using test::read_text;
using test::run_cli;
using test::run_program;

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

struct Scan {
  test::TempDir dir{"hostile"};
  fs::path input = dir / "s.xyz";
  Scan() { test::write_xyz(input, test::sphere_uniform(2000, 1.0, {}, 8)); }
};

TEST(HostileCli, AFifoAsInputIsAnErrorNotAWaitForever) {
  const Scan scan;
  const fs::path fifo = scan.dir / "pipe.xyz";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto r = run_cli({"reconstruct", fifo.string(), (scan.dir / "o.ply").string()});
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_TRUE(has(r.err, fifo.string() + ": cannot read points from a FIFO (named pipe)")) << r.err;
  const auto device = run_cli({"reconstruct", "/dev/zero", (scan.dir / "o.ply").string()});
  EXPECT_EQ(device.status, 1) << device.err;
}

TEST(HostileCli, AnOutputNameOf250BytesIsWritten) {
  const Scan scan;
  const fs::path out = scan.dir / (std::string(246, 'm') + ".ply");  // 250 bytes
  const auto r = run_cli({"reconstruct", scan.input.string(), out.string(), "--workdir", (scan.dir / "w").string()});
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(out));
}

TEST(HostileCli, AFileSizeLimitIsAClearErrorWithNoTemporaryLeft) {
  const Scan scan;
  const auto r = run_program("/usr/bin/prlimit", {"--fsize=20000", CRUST_CLI_PATH, "reconstruct", scan.input.string(),
                                                  (scan.dir / "o.ply").string()});
  EXPECT_EQ(r.status, 1) << "not killed by SIGXFSZ\n" << r.err;
  EXPECT_TRUE(has(r.err, "File too large")) << r.err;
  EXPECT_EQ(test::dir_entries(scan.dir.path()), std::vector<std::string>{"s.xyz"}) << "nothing left";
}

TEST(HostileCli, TheHtmlReportFailingLeavesNoMeshEither) {
  // the mesh is about 100 KB, the page with its viewer far more: the page's write fails
  const Scan scan;
  const fs::path out = scan.dir / "o.ply", page = scan.dir / "o.html";
  const auto r = run_program("/usr/bin/prlimit", {"--fsize=400000", CRUST_CLI_PATH, "reconstruct", scan.input.string(),
                                                  out.string(), "--html", page.string(), "--report",
                                                  (scan.dir / "o.json").string()});
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_FALSE(fs::exists(out)) << "all outputs or none";
  EXPECT_FALSE(fs::exists(scan.dir / "o.json"));
  EXPECT_EQ(test::dir_entries(scan.dir.path()), std::vector<std::string>{"s.xyz"}) << "nothing left";
}

TEST(HostileCli, WritingToAFullStdoutIsAnError) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"config", "--defaults"}, std::vector<std::string>{"config", "--stages"}}) {
    const auto r = run_program("/bin/sh", {"-c", std::string(CRUST_CLI_PATH) + " " + args[0] + " " + args[1] +
                                                     " > /dev/full"});
    EXPECT_EQ(r.status, 1) << args[1] << ": " << r.err;
    EXPECT_TRUE(has(r.err, "cannot write to standard output")) << r.err;
  }
}

TEST(HostileCli, ReconstructCreatesAMissingOutputDirectoryAsRunDoes) {
  const Scan scan;
  const fs::path out = scan.dir / "new" / "deeper" / "o.ply";
  const auto r = run_cli({"reconstruct", scan.input.string(), out.string()});
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(out));
}

TEST(HostileCli, AJobWhoseOutputsHaveNoDirectoryRuns) {
  for (const std::string pattern : {"{stem}.ply", "./{stem}.ply"}) {
    const Scan scan;
    test::write_text(scan.dir / "job.toml", "inputs = [\"s.xyz\"]\noutput = \"" + pattern + "\"\n");
    const auto r = run_cli({"run", "job.toml"}, scan.dir.path());
    EXPECT_EQ(r.status, 0) << pattern << ": " << r.err;
    EXPECT_TRUE(fs::exists(scan.dir / "s.ply")) << pattern;
  }
}

TEST(HostileCli, AChangedSettingRerunsTheItemAndASkippedItemKeepsItsFigures) {
  const Scan scan;
  test::write_text(scan.dir / "job.toml", "inputs = [\"s.xyz\"]\noutput = \"out/{stem}.ply\"\n");
  ASSERT_EQ(run_cli({"run", "job.toml"}, scan.dir.path()).status, 0);
  const std::string first = read_text(scan.dir / "out" / "crust-run.json");
  ASSERT_TRUE(has(first, "\"status\": \"ok\"")) << first;
  const auto again = run_cli({"run", "job.toml"}, scan.dir.path());
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_TRUE(has(again.err, "skipped")) << again.err;
  const std::string skipped = read_text(scan.dir / "out" / "crust-run.json");
  EXPECT_TRUE(has(skipped, "\"status\": \"skipped\"")) << skipped;
  EXPECT_FALSE(has(skipped, "\"points\": 0,")) << "the figures of the run that made it\n" << skipped;
  const auto changed = run_cli({"run", "job.toml", "--set", "crust.theta_deg=30"}, scan.dir.path());
  ASSERT_EQ(changed.status, 0) << changed.err;
  EXPECT_TRUE(has(changed.err, "was made with other settings: made again")) << changed.err;
  EXPECT_TRUE(has(read_text(scan.dir / "out" / "crust-run.json"), "\"status\": \"ok\""));
}

TEST(HostileCli, ReportOutputOntoWhatItReadsIsRefused) {
  const Scan scan;
  const fs::path out = scan.dir / "o.ply", json = scan.dir / "o.json";
  ASSERT_EQ(run_cli({"reconstruct", scan.input.string(), out.string(), "--report", json.string()}).status, 0);
  const std::string input = read_text(scan.input), mesh = read_text(out), report = read_text(json);
  fs::create_symlink(json, scan.dir / "alias.html");
  for (const fs::path& target : {scan.input, out, scan.dir / "alias.html"}) {
    const auto r = run_cli({"report", json.string(), "-o", target.string()});
    EXPECT_EQ(r.status, 1) << target << ": " << r.err;
  }
  EXPECT_EQ(read_text(scan.input), input);
  EXPECT_EQ(read_text(out), mesh);
  EXPECT_EQ(read_text(json), report);
}

TEST(HostileCli, AnInputNamedLikeAnHtmlCommentDoesNotHideTheReport) {
  const Scan scan;
  const fs::path odd = scan.dir / "<!--<script>.xyz";
  fs::copy_file(scan.input, odd);
  const fs::path page = scan.dir / "o.html";
  const auto r = run_cli({"reconstruct", odd.string(), (scan.dir / "o.ply").string(), "--html", page.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string html = read_text(page);
  const std::size_t from = html.find("id=\"crust-run\">");
  ASSERT_NE(from, std::string::npos);
  const std::string block = html.substr(from, html.find("</script>", from) - from);
  EXPECT_FALSE(has(block.substr(15), "<")) << "no '<' inside the JSON block";
  EXPECT_TRUE(has(block, "\\u003c!--\\u003cscript>.xyz")) << block.substr(0, 400);
}

/// `crust ARGS` under a wall-clock limit: its exit status, 124 when the limit ended it.
test::CliResult run_limited(int seconds, const std::vector<std::string>& args) {
  std::vector<std::string> argv = {std::to_string(seconds), CRUST_CLI_PATH};
  argv.insert(argv.end(), args.begin(), args.end());
  return run_program("/usr/bin/timeout", argv);
}

TEST(HostileCli, OnePointFarAwayDoesNotHangTheOutliers) {
  // the kNN's rings of empty cells grew with the cube of the distance (past 2 minutes at 1e4)
  const test::TempDir dir{"far-point"};
  std::vector<Vec3> points = test::sphere_uniform(20000, 1.0, {}, 4);
  points.push_back({1e4, 0, 0});
  test::write_xyz(dir / "far.xyz", points);
  const auto r = run_limited(30, {"reconstruct", (dir / "far.xyz").string(), (dir / "far.ply").string()});
  EXPECT_EQ(r.status, 0) << "124: it hung\n" << r.err;
  EXPECT_TRUE(has(r.err, "[outliers]")) << r.err;
}

TEST(HostileCli, ManyCopiesOfOnePointAndASparseDensityDoNotHang) {
  // 5,000 copies of one point beside 50 others hung the outliers and the analysis; so did
  // grid.density = 0.01
  const test::TempDir dir{"copies"};
  std::vector<Vec3> points(5000, Vec3{0.5, 0.25, 0.125});
  for (const Vec3& p : test::sphere_uniform(50, 1.0, {}, 6)) points.push_back(p);
  test::write_xyz(dir / "copies.xyz", points);
  const auto copies = run_limited(30, {"reconstruct", (dir / "copies.xyz").string(), (dir / "c.ply").string()});
  EXPECT_EQ(copies.status, 0) << "124: it hung\n" << copies.err;
  EXPECT_TRUE(has(copies.err, "merged 4999 exact duplicate points")) << copies.err;
  test::write_xyz(dir / "s.xyz", test::sphere_uniform(20000, 1.0, {}, 7));
  const auto sparse = run_limited(30, {"reconstruct", (dir / "s.xyz").string(), (dir / "s.ply").string(), "--set",
                                       "grid.density=0.01"});
  EXPECT_EQ(sparse.status, 0) << "124: it hung\n" << sparse.err;
}

TEST(HostileCli, TwoSpheresFarApartKeepEveryPointAndATinyOneIsRefused) {
  // the grid's float32 records merged 1,737 of 10,000 distinct points as "exact duplicates"
  const test::TempDir dir{"far-spheres"};
  std::vector<Vec3> points = test::sphere_uniform(5000, 1.0, {}, 9);
  for (const Vec3& p : test::sphere_uniform(5000, 1.0, {1e6, 0, 1e6}, 10)) points.push_back(p);
  test::write_xyz(dir / "two.xyz", points);
  const auto r = run_cli({"reconstruct", (dir / "two.xyz").string(), (dir / "two.ply").string(), "--report",
                          (dir / "two.json").string()});
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string report = read_text(dir / "two.json");
  EXPECT_TRUE(has(report, "\"not_vertex_duplicate\": 0,")) << report.substr(0, 2000);
  EXPECT_TRUE(has(report, "\"vertices\": 10000,")) << report.substr(0, 2000);
  const auto inspect = run_cli({"inspect", (dir / "two.ply").string()});
  ASSERT_EQ(inspect.status, 0) << inspect.err;
  EXPECT_TRUE(has(inspect.out, "components             2")) << inspect.out;
  EXPECT_TRUE(has(inspect.out, "boundary loops         0")) << inspect.out;
  // a sphere of radius 1e-310 made an empty mesh, exit 0: now a clear error
  std::vector<Vec3> tiny = test::sphere_uniform(3000, 1.0, {}, 11);
  for (Vec3& p : tiny) p = p * 1e-310;
  test::write_xyz(dir / "tiny.xyz", tiny);
  const auto refused = run_cli({"reconstruct", (dir / "tiny.xyz").string(), (dir / "tiny.ply").string()});
  EXPECT_EQ(refused.status, 1) << refused.err;
  EXPECT_TRUE(has(refused.err, "tiny.xyz: the points span only ")) << refused.err;
  EXPECT_FALSE(fs::exists(dir / "tiny.ply"));
}

/// Triangles whose normal is more than 25 degrees off the radius of the nearer of two spheres.
std::size_t tilted_triangles(const Mesh& mesh, const Vec3& c0, const Vec3& c1) {
  std::size_t tilted = 0;
  for (const Triangle& t : mesh.triangles) {
    const Vec3 a = mesh.vertices[t[0]] + mesh.origin, b = mesh.vertices[t[1]] + mesh.origin,
               c = mesh.vertices[t[2]] + mesh.origin;
    const Vec3 n = cross(b - a, c - a), m = (a + b + c) / 3.0;
    const Vec3 r = norm(m - c0) < norm(m - c1) ? m - c0 : m - c1;
    tilted += std::fabs(dot(n, r)) < 0.9 * norm(n) * norm(r);
  }
  return tilted;
}

TEST(HostileCli, DecimatedSpheresFarApartAreReplayedAsWellAsNearOnes) {
  // the merge graph's float32 positions, 0.06 steps 1e6 from the bounding-box centre, folded
  // the replay: 1,285 of 80k triangles tilted, against 2 for spheres 3 apart
  const test::TempDir dir{"far-replay"};
  std::size_t tilted[2] = {0, 0};
  for (const int far : {0, 1}) {
    const Vec3 other = far ? Vec3{1e6, -2e6, 1e6} : Vec3{3, 0, 0};
    std::vector<Vec3> points = test::sphere_uniform(20000, 1.0, {}, 12);
    for (const Vec3& p : test::sphere_uniform(20000, 1.0, other, 13)) points.push_back(p);
    const fs::path in = dir / ("s" + std::to_string(far) + ".xyz"), out = dir / ("s" + std::to_string(far) + ".ply");
    test::write_xyz(in, points);
    const auto r = run_cli({"reconstruct", in.string(), out.string(), "--set", "decimate.target_points=10000"});
    ASSERT_EQ(r.status, 0) << r.err;
    ASSERT_TRUE(has(r.err, "[replay]")) << r.err;
    const Mesh mesh = read_mesh(out);
    EXPECT_EQ(mesh.vertices.size(), points.size());
    tilted[far] = tilted_triangles(mesh, {}, other);
  }
  EXPECT_LE(tilted[1], tilted[0] + 10) << tilted[0] << " tilted for spheres 3 apart";
  EXPECT_LT(tilted[1], 80u);
}

}  // namespace
}  // namespace crust
