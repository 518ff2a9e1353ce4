// The HTML run report: `crust run` writes crust-run.json and report.html beside the outputs,
// `crust reconstruct --html` a page of one item, `crust report` regenerates a page from the
// JSON. The page carries the run's JSON and the files its viewer shows (checked here byte for
// byte); the viewer itself is tested in a real browser (tests/browser).
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "pipeline/report_files.hpp"
#include "support/cli.hpp"
#include "support/cli_checks.hpp"
#include "support/surfaces.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

using nlohmann::json;
using test::has;
using test::run_cli;
namespace fs = std::filesystem;
using namespace std::string_literals;

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string decode_base64(const std::string& text) {
  const std::string digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::uint32_t bits = 0;
  int count = 0;
  for (const char c : text) {
    if (c == '=') break;
    bits = bits << 6 | static_cast<std::uint32_t>(digits.find(c));
    if ((count += 6) >= 8) out += static_cast<char>((bits >> (count -= 8)) & 0xff);
  }
  return out;
}

/// The JSON of a page's <script type="application/json" id=ID> block.
json page_block(const std::string& html, const std::string& id) {
  const std::string open = "<script type=\"application/json\" id=\"" + id + "\">";
  const auto begin = html.find(open);
  if (begin == std::string::npos) return {};
  const auto from = begin + open.size();
  std::string text = html.substr(from, html.find("</script>", from) - from);
  for (auto pos = text.find("<\\/"); pos != std::string::npos; pos = text.find("<\\/", pos)) text.replace(pos, 3, "</");
  return json::parse(text);
}

std::vector<const json*> files_of(const json& files, std::size_t item, const std::string& role) {
  std::vector<const json*> out;
  for (const json& f : files["files"])
    if (f["item"] == item && f["role"] == role) out.push_back(&f);
  return out;
}

struct Batch {
  test::TempDir dir{"html-report"};
  std::vector<Vec3> sphere = test::sphere_uniform(3000, 1.0, {0.5, -1.0, 2.0}, 11);
  Batch() {
    test::write_xyz(dir / "sphere.xyz", sphere);
    test::write_text(dir / "broken.ply", "ply\nformat ascii 1.0\nelement vertex 10\nproperty float x\nend_header\n1\n");
    test::write_text(dir / "job.toml", "inputs = [\"sphere.xyz\", \"broken.ply\"]\noutput = \"out/{stem}.drc\"\n"
                                       "[run]\nthreads = 1\n");
  }
  fs::path out(const std::string& name) const { return dir / "out" / name; }
};

TEST(HtmlReport, AJobWritesItsRunJsonAndAPageWithEveryItemAndTheFilesItShows) {
  const Batch b;
  const auto r = run_cli({"run", (b.dir / "job.toml").string()});
  EXPECT_EQ(r.status, 1) << "one input failed";
  ASSERT_TRUE(fs::exists(b.out("report.html"))) << r.err;
  EXPECT_TRUE(has(r.err, "report: " + b.out("report.html").string())) << r.err;
  const json run = json::parse(read_file(b.out("crust-run.json")));
  ASSERT_EQ(run["items"].size(), 2u);
  const json& ok = run["items"][0];
  const json& failed = run["items"][1];
  EXPECT_EQ(ok["status"], "ok");
  EXPECT_EQ(ok["points"], 3000);
  EXPECT_EQ(ok["triangles"], 2 * 3000 - 4);  // closed, genus 0, every point a vertex
  EXPECT_EQ(ok["output_bytes"], fs::file_size(b.out("sphere.drc")));
  EXPECT_EQ(ok["report"]["inspection"]["boundary_edges"], 0);
  const json& memory = ok["report"]["memory_samples"];
  ASSERT_GE(memory["seconds"].size(), 1u);
  EXPECT_EQ(memory["private_bytes"].size(), memory["seconds"].size());
  EXPECT_EQ(memory["rss_bytes"].size(), memory["seconds"].size());
  for (std::size_t i = 1; i < memory["seconds"].size(); ++i) EXPECT_GT(memory["seconds"][i], memory["seconds"][i - 1]);
  double previous_end = 0;
  for (const json& stage : ok["report"]["stages"]) {
    EXPECT_GE(stage["start"].get<double>(), previous_end - 1e-6) << stage["name"] << ": stages follow each other";
    previous_end = stage["start"].get<double>() + stage["seconds"].get<double>();
  }
  EXPECT_EQ(failed["status"], "FAILED");
  EXPECT_TRUE(has(failed["error"].get<std::string>(), "broken.ply")) << failed["error"];
  EXPECT_TRUE(failed["report"].is_null());

  const std::string html = read_file(b.out("report.html"));
  EXPECT_EQ(page_block(html, "crust-run"), run);
  const json files = page_block(html, "crust-files");
  const auto mesh = files_of(files, 0, "mesh");
  ASSERT_EQ(mesh.size(), 1u);
  EXPECT_EQ((*mesh[0])["format"], "drc");
  EXPECT_EQ(decode_base64((*mesh[0])["base64"]), read_file(b.out("sphere.drc")));
  const auto points = files_of(files, 0, "points");
  ASSERT_EQ(points.size(), 1u);
  const std::string xyz = decode_base64((*points[0])["base64"]);
  ASSERT_EQ(xyz.size(), b.sphere.size() * 3 * sizeof(float));
  float last[3];
  std::memcpy(last, xyz.data() + xyz.size() - sizeof last, sizeof last);
  const json& origin = (*points[0])["origin"];  // the points are float32 relative to it
  ASSERT_TRUE(origin.is_array() && origin.size() == 3) << *points[0];
  EXPECT_NEAR(last[0] + origin[0].get<double>(), b.sphere.back().x, 1e-6);
  EXPECT_NEAR(last[2] + origin[2].get<double>(), b.sphere.back().z, 1e-6);
  bool failed_mesh_omitted = false;
  for (const json& o : files["omitted"]) failed_mesh_omitted |= o["item"] == 1 && o["role"] == "mesh";
  EXPECT_TRUE(failed_mesh_omitted) << files["omitted"];
}

TEST(HtmlReport, CrustReportRegeneratesTheSamePageFromTheRunDirectory) {
  const Batch b;
  run_cli({"run", (b.dir / "job.toml").string()});
  const fs::path again = b.dir / "again.html";
  const auto r = run_cli({"report", b.out("").string(), "-o", again.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(read_file(again), read_file(b.out("report.html")));
  // without -o the page goes beside the JSON; a moved run (relative paths) still finds its files
  fs::remove(b.out("report.html"));
  ASSERT_EQ(run_cli({"report", b.out("crust-run.json").string()}).status, 0);
  EXPECT_EQ(read_file(again), read_file(b.out("report.html")));
}

TEST(HtmlReport, ReconstructWritesAPageOfOneItemAndATiledOutputShowsItsTiles) {
  const Batch b;
  const fs::path html = b.dir / "one.html";
  const auto r = run_cli({"reconstruct", (b.dir / "sphere.xyz").string(), (b.dir / "s.drc").string(), "--html",
                          html.string(), "--set", "output.tiles=true", "--set", "output.tile_max_faces=2000"});
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string page = read_file(html);
  const json run = page_block(page, "crust-run");
  ASSERT_EQ(run["items"].size(), 1u);
  EXPECT_EQ(run["items"][0]["report"]["inspection"]["faces"], 2 * 3000 - 4);
  const json files = page_block(page, "crust-files");
  ASSERT_EQ(files_of(files, 0, "tileset").size(), 1u);
  const json tileset = json::parse(decode_base64((*files_of(files, 0, "tileset")[0])["base64"]));
  const auto tiles = files_of(files, 0, "tile");
  EXPECT_EQ(tiles.size(), tileset["root"]["children"].size());
  EXPECT_GE(tiles.size(), 3u);
  for (const json* tile : tiles) {
    EXPECT_EQ((*tile)["format"], "glb");
    const std::string name = (*tile)["name"];
    EXPECT_EQ(decode_base64((*tile)["base64"]), read_file(b.dir / "s" / name)) << name;
  }
}

TEST(HtmlReport, WhatIsNotAReportGetsAnErrorNamingTheFile) {
  const Batch b;
  const auto missing = run_cli({"report", (b.dir / "none.json").string()});
  EXPECT_EQ(missing.status, 1);
  EXPECT_TRUE(has(missing.err, "none.json")) << missing.err;
  const auto toml = run_cli({"report", (b.dir / "job.toml").string()});
  EXPECT_EQ(toml.status, 1);
  EXPECT_TRUE(has(toml.err, "job.toml: not valid JSON")) << toml.err;
  test::write_text(b.dir / "other.json", "{\"points\": 3}");
  const auto other = run_cli({"report", (b.dir / "other.json").string()});
  EXPECT_EQ(other.status, 1);
  EXPECT_TRUE(has(other.err, "other.json: not a crust report")) << other.err;
  const auto dir = run_cli({"report", b.dir.path().string()});
  EXPECT_EQ(dir.status, 1);
  EXPECT_TRUE(has(dir.err, "without crust-run.json")) << dir.err;
  EXPECT_FALSE(fs::exists(b.dir / "other.html"));
}

TEST(HtmlReport, Base64IsRfc4648) {
  const std::pair<const char*, const char*> cases[] = {{"", ""},         {"f", "Zg=="},         {"fo", "Zm8="},
                                                       {"foo", "Zm9v"},  {"foob", "Zm9vYg=="}, {"fooba", "Zm9vYmE="},
                                                       {"foobar", "Zm9vYmFy"}};
  for (const auto& [plain, encoded] : cases) EXPECT_EQ(detail::base64(plain), encoded) << plain;
  const std::string bytes = "\xff\x00\x80\x7f"s;
  EXPECT_EQ(decode_base64(detail::base64(bytes)), bytes);
}

}  // namespace
}  // namespace crust
