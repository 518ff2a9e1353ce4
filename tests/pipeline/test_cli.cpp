// End-to-end tests of the crust command line: exit status, the error line, the files left.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdlib>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

#include "crust/pipeline/config.hpp"
#include "crust/io/mesh_io.hpp"
#include "crust/mesh/mesh_topology.hpp"
#include "support/cli.hpp"
#include "support/cli_checks.hpp"
#include "support/surfaces.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

namespace fs = std::filesystem;
using test::error_lines;
using test::expect_bad_input;
using test::expect_failure;
using test::has;
using test::read_text;
using test::run_cli;
using test::Sandbox;
using test::Strings;
using test::write_text;

/// The lines of an XYZ file as write_xyz() writes them (shortest round-trip, exact).
Strings xyz_lines(const std::vector<Vec3>& points, const fs::path& scratch) {
  test::write_xyz(scratch, points);
  Strings lines;
  std::istringstream in(read_text(scratch));
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  fs::remove(scratch);
  return lines;
}

std::string join_lines(const Strings& lines) {
  std::string text;
  for (const auto& l : lines) text += l + "\n";
  return text;
}

/// The JSON object of stage `name` in a report ("" when absent), for loose string checks.
std::string stage_json(const std::string& json, const std::string& name) {
  const auto start = json.find("{\"name\": \"" + name + "\"");
  if (start == std::string::npos) return {};
  return json.substr(start, json.find('}', start) - start + 1);
}

/// The number after `"key": ` in `json`, NaN when the key is absent.
double json_count(const std::string& json, const std::string& key) {
  const std::string tag = "\"" + key + "\": ";
  const auto at = json.find(tag);
  return at == std::string::npos ? std::nan("") : std::strtod(json.c_str() + at + tag.size(), nullptr);
}

std::string text_points(std::initializer_list<std::tuple<double, double, double>> points) {
  std::ostringstream out;
  for (const auto& [x, y, z] : points) out << x << " " << y << " " << z << "\n";
  return out.str();
}

// ---- success -----------------------------------------------------------------------------

TEST(CliReconstruct, SphereToPlyAndOffWithReport) {
  const Sandbox box;
  test::write_xyz(box.in / "sphere.xyz", test::sphere_uniform(3000));
  for (const std::string ext : {"ply", "off"}) {
    SCOPED_TRACE(ext);
    const auto mesh_path = box.out / ("sphere." + ext);
    const auto report_path = box.out / ("sphere-" + ext + ".json");
    const auto r = run_cli({"reconstruct", box.input("sphere.xyz"), mesh_path.string(), "--report",
                            report_path.string(), "--threads", "1"});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(error_lines(r.err), Strings{});
    const Mesh mesh = read_mesh(mesh_path);
    EXPECT_EQ(mesh.vertices.size(), 3000u);
    EXPECT_EQ(mesh.triangles.size(), 2u * 3000 - 4);
    EXPECT_EQ(analyze_topology(mesh).boundary_edges, 0u);

    const std::string json = read_text(report_path);
    for (const char* key : {"\"stages\"", "\"peak_rss_bytes\"", "\"peak_private_bytes\""})
      EXPECT_TRUE(has(json, key)) << key << " missing:\n" << json;
    EXPECT_GT(json_count(json, "peak_rss_bytes"), 0);
    const std::string delaunay = stage_json(json, "delaunay");
    ASSERT_FALSE(delaunay.empty()) << json;
    EXPECT_GT(json_count(delaunay, "tetrahedra"), 3000) << delaunay;
  }
  EXPECT_EQ(test::dir_entries(box.out), (Strings{"sphere-off.json", "sphere-ply.json", "sphere.off", "sphere.ply"}));
}

TEST(CliConfig, DefaultsListEveryKeyAndParseBack) {
  const auto r = run_cli({"config", "--defaults"});
  ASSERT_EQ(r.status, 0) << r.err;
  for (const auto& key : config_keys()) {  // "crust.theta_deg" is "theta_deg = " under "[crust]"
    const auto dot = key.find('.');
    const std::string section = dot == std::string::npos ? std::string() : key.substr(0, dot);
    const std::string name = dot == std::string::npos ? key : key.substr(dot + 1);
    if (!section.empty()) {
      EXPECT_TRUE(has(r.out, std::string("[").append(section).append("]"))) << key;
    }
    EXPECT_TRUE(has(r.out, std::string("\n").append(name).append(" = "))) << key;
  }
  const Sandbox box;
  write_text(box.in / "defaults.toml", r.out);
  test::write_xyz(box.in / "sphere.xyz", test::sphere_uniform(500));
  const auto run = run_cli({"reconstruct", box.input("sphere.xyz"), box.output("sphere.ply"), "--config",
                            box.input("defaults.toml")});
  EXPECT_EQ(run.status, 0) << run.err;
  EXPECT_TRUE(fs::exists(box.out / "sphere.ply"));
}

// ---- usage errors: exit 2 ----------------------------------------------------------------

TEST(CliUsage, WrongCommandLinesExitTwoAndWriteNothing) {
  const Sandbox box;
  test::write_xyz(box.in / "sphere.xyz", test::sphere_uniform(100));
  const std::string in = box.input("sphere.xyz"), out = box.output("mesh.ply");
  struct Case {
    const char* what;
    Strings args;
    Strings needles;
  };
  const std::vector<Case> cases = {
      {"no subcommand", {}, {"subcommand"}},
      {"unknown option", {"reconstruct", in, out, "--bogus"}, {"--bogus"}},
      {"missing OUTPUT", {"reconstruct", in}, {"OUTPUT", "required"}},
      {"unsupported output", {"reconstruct", in, box.output("mesh.xyz")}, {"mesh.xyz", "unsupported output format"}},
      {"negative threads", {"reconstruct", in, out, "--threads", "-1"}, {"--threads", "-1"}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    expect_failure(run_cli(c.args), 2, c.needles, box.out);
  }
}

// ---- bad input: exit 1, one error line naming the file -----------------------------------

TEST(CliBadInput, MissingEmptyAndTooFewPoints) {
  expect_bad_input("missing.xyz", std::nullopt, {"cannot open"});
  expect_bad_input("empty.xyz", "", {"empty"});
  expect_bad_input("three.xyz", text_points({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}), {"fewer than 4 distinct"});
  // 10 records, but only 3 distinct positions.
  expect_bad_input("repeated.xyz",
                   text_points({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 0},
                                {1, 0, 0}, {0, 1, 0}, {0, 0, 0}}),
                   {"fewer than 4 distinct", "3 distinct of 10"});
}

TEST(CliBadInput, CoplanarAndCollinearPoints) {
  std::ostringstream grid, line;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) grid << i << " " << j << " 0\n";
  for (int i = 0; i < 20; ++i) line << i << " " << 2 * i << " " << -3 * i << "\n";
  expect_bad_input("plane.xyz", grid.str(), {"coplanar"});
  expect_bad_input("line.xyz", line.str(), {"collinear"});
}

TEST(CliBadInput, TruncatedAndMalformedPly) {
  std::string ply = "ply\nformat binary_little_endian 1.0\nelement vertex 100\n"
                    "property float x\nproperty float y\nproperty float z\nend_header\n";
  for (const Vec3& p : test::sphere_uniform(50)) {  // half of the announced vertices
    for (int i = 0; i < 3; ++i) {
      const auto bits = std::bit_cast<std::uint32_t>(static_cast<float>(p[i]));
      for (int b = 0; b < 4; ++b) ply += static_cast<char>((bits >> (8 * b)) & 0xff);
    }
  }
  ply += "xy";  // and a partial record
  expect_bad_input("truncated.ply", ply, {"truncated"});
  expect_bad_input("header.ply", "ply\nformat binary_little_endian 1.0\nelement vertex abc\nend_header\n",
                   {"header", "line 3"});
}

TEST(CliBadInput, NonNumberTokenNamesTheLine) {
  expect_bad_input("token.xyz", "0 0 0\n1 0 0\n0 1 zero\n0 0 1\n", {"line 3", "zero"});
}

TEST(CliBadInput, UnknownConfigKeyAndBadConfigValue) {
  const Sandbox box;
  test::write_xyz(box.in / "sphere.xyz", test::sphere_uniform(100));
  const auto typo = run_cli({"reconstruct", box.input("sphere.xyz"), box.output("mesh.ply"), "--set",
                             "crust.theta_dg=30"});
  expect_failure(typo, 1, {"crust.theta_dg", "did you mean", "crust.theta_deg"}, box.out);

  write_text(box.in / "bad.toml", "[crust]\ntheta_deg = 120\n");
  const auto bad = run_cli({"reconstruct", box.input("sphere.xyz"), box.output("mesh.ply"), "--config",
                            box.input("bad.toml")});
  expect_failure(bad, 1, {"bad.toml", "crust.theta_deg", "must be"}, box.out);
}

// ---- robustness: NaN/Inf, duplicates, large offsets ---------------------------------------

TEST(CliRobust, NonFinitePointsAreDroppedAndCounted) {
  const Sandbox box;
  Strings lines = xyz_lines(test::sphere_uniform(2000), box.in / "scratch.xyz");
  const Strings bad = {"nan nan nan", "inf 0 0", "0 -inf 0", "nan 1 1", "1 1 inf"};
  for (std::size_t i = 0; i < bad.size(); ++i)
    lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(i * 400), bad[i]);
  write_text(box.in / "nan.xyz", join_lines(lines));
  const auto r = run_cli({"reconstruct", box.input("nan.xyz"), box.output("mesh.ply"), "--report",
                          box.output("report.json")});
  ASSERT_EQ(r.status, 0) << r.err;
  Strings warnings;  // one warning, not one per layer that notices
  std::istringstream log(r.err);
  for (std::string line; std::getline(log, line);)
    if (has(line, " warning ") && has(line, "dropped")) warnings.push_back(line);
  ASSERT_EQ(warnings.size(), 1u) << r.err;
  EXPECT_TRUE(has(warnings[0], "nan.xyz") && has(warnings[0], "dropped 5 ")) << warnings[0];
  EXPECT_EQ(json_count(stage_json(read_text(box.out / "report.json"), "prepare"), "dropped_nonfinite"), 5);
  const Mesh mesh = read_mesh(box.out / "mesh.ply");
  EXPECT_EQ(mesh.vertices.size(), 2000u);
  EXPECT_EQ(mesh.triangles.size(), 2u * 2000 - 4);
}

TEST(CliRobust, ExactDuplicatesAreMergedAndCounted) {
  const Sandbox box;
  std::vector<Vec3> points = test::sphere_uniform(2000, 1.0, {}, 7);
  for (std::size_t i = 0; i < 100; ++i) points.push_back(points[i * 17]);
  test::write_xyz(box.in / "dup.xyz", points);
  const auto r = run_cli({"reconstruct", box.input("dup.xyz"), box.output("mesh.ply"), "--report",
                          box.output("report.json")});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(has(r.err, "merged 100 ")) << r.err;
  EXPECT_EQ(json_count(stage_json(read_text(box.out / "report.json"), "prepare"), "duplicates_merged"), 100);
  EXPECT_EQ(read_mesh(box.out / "mesh.ply").vertices.size(), 2000u);
}

TEST(CliRobust, LargeOffsetsKeepEveryCoordinateExact) {
  const Sandbox box;
  const std::vector<Vec3> points = test::sphere_uniform(2000, 1.0, {6'000'000, -3'000'000, 500}, 3);
  test::write_xyz(box.in / "far.xyz", points);
  const auto r = run_cli({"reconstruct", box.input("far.xyz"), box.output("far.ply")});
  ASSERT_EQ(r.status, 0) << r.err;
  const Mesh mesh = read_mesh(box.out / "far.ply");
  const Topology topo = analyze_topology(mesh);
  EXPECT_EQ(topo.boundary_edges, 0u);
  EXPECT_EQ(topo.nonmanifold_edges, 0u);
  EXPECT_EQ(topo.components, 1u);
  EXPECT_EQ(mesh.vertices.size(), points.size());
  using Key = std::tuple<double, double, double>;
  std::set<Key> input;
  for (const Vec3& p : points) input.emplace(p.x, p.y, p.z);
  std::size_t off_input = 0;
  for (const Vec3& v : mesh.vertices) {
    const Vec3 p = mesh.origin + v;
    off_input += input.count({p.x, p.y, p.z}) == 0;
  }
  EXPECT_EQ(off_input, 0u) << "vertices whose coordinates are not exactly an input point";
}

// ---- atomic output -----------------------------------------------------------------------

TEST(CliAtomicOutput, AnOutputDirectoryThatCannotBeCreatedFailsBeforeTheWork) {
  // a missing one is created (issue 36, as `crust run` does): one under a file cannot be
  const Sandbox box;
  test::write_xyz(box.in / "sphere.xyz", test::sphere_uniform(500));
  write_text(box.out / "nodir", "a file, not a directory\n");
  const auto r = run_cli({"reconstruct", box.input("sphere.xyz"), box.output("nodir/mesh.ply")});
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_TRUE(has(r.err, "nodir/mesh.ply: cannot create its directory")) << r.err;
  EXPECT_FALSE(has(r.err, "[grid]")) << "found before the work starts";
}

TEST(CliAtomicOutput, FailedRunLeavesAnExistingOutputUntouched) {
  const Sandbox box;
  std::ostringstream grid;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) grid << i << " " << j << " 0\n";
  write_text(box.in / "plane.xyz", grid.str());
  const std::string old = "ply\nnot really a mesh, but the user's old file\n";
  write_text(box.out / "mesh.ply", old);
  const auto r = run_cli({"reconstruct", box.input("plane.xyz"), box.output("mesh.ply")});
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_TRUE(has(r.err, "coplanar")) << r.err;
  EXPECT_EQ(read_text(box.out / "mesh.ply"), old);
  EXPECT_EQ(test::dir_entries(box.out), Strings{"mesh.ply"}) << "no temporary is left";
}

// ---- job files ---------------------------------------------------------------------------

TEST(CliJob, OutputsAreRelativeToTheJobFile) {
  const Sandbox box;
  const fs::path job_dir = box.dir / "job";
  fs::create_directory(job_dir);
  test::write_xyz(job_dir / "a.xyz", test::sphere_uniform(800, 1.0, {}, 11));
  test::write_xyz(job_dir / "b.xyz", test::sphere_uniform(900, 2.0, {5, 0, 0}, 12));
  write_text(job_dir / "job.toml",
             "inputs = [\"a.xyz\", \"b.xyz\"]\noutput = \"out/{stem}.ply\"\nreport = \"out/{stem}.json\"\n"
             "[run]\nthreads = 1\n");
  // Run from the sandbox root with a relative job path: paths resolve against the job file.
  const auto r = run_cli({"run", "job/job.toml"}, box.dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(test::dir_entries(job_dir / "out"), (Strings{"a.json", "a.ply", "b.json", "b.ply", "crust-run.json", "report.html"}));
  EXPECT_EQ(read_mesh(job_dir / "out/a.ply").vertices.size(), 800u);
  EXPECT_EQ(read_mesh(job_dir / "out/b.ply").vertices.size(), 900u);
  EXPECT_TRUE(has(read_text(job_dir / "out/b.json"), "\"stages\""));
}

TEST(CliJob, OneBadInputFailsOnlyThatItem) {
  const Sandbox box;
  test::write_xyz(box.in / "good.xyz", test::sphere_uniform(800));
  write_text(box.in / "flat.xyz", text_points({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 3, 0}}));
  write_text(box.in / "job.toml", "inputs = [\"good.xyz\", \"flat.xyz\"]\noutput = \"" + box.out.string() +
                                      "/{stem}.ply\"\nreport = \"" + box.out.string() + "/{stem}.json\"\n");
  const auto r = run_cli({"run", box.input("job.toml")});
  EXPECT_EQ(r.status, 1) << r.err;
  const Strings errors = error_lines(r.err);
  ASSERT_EQ(errors.size(), 1u) << r.err;
  EXPECT_TRUE(has(errors[0], "flat.xyz")) << errors[0];
  EXPECT_TRUE(has(errors[0], "coplanar")) << errors[0];
  EXPECT_EQ(test::dir_entries(box.out), (Strings{"crust-run.json", "good.json", "good.ply", "report.html"}));
  EXPECT_EQ(read_mesh(box.out / "good.ply").vertices.size(), 800u);
}

}  // namespace
}  // namespace crust
