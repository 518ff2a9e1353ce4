// Outlier removal, Laplace and normal denoising, translation back (thesis 5.5, 7.2).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <set>
#include <sstream>
#include <tuple>
#include <vector>

#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include "crust/grid/disk_grid.hpp"
#include "crust/util/error.hpp"
#include "crust/io/mesh_io.hpp"
#include "crust/pipeline/pipeline.hpp"
#include "crust/io/point_io.hpp"
#include "crust/preprocess/preprocess.hpp"
#include "pipeline/preprocess_stage.hpp"
#include "support/reconstruction_checks.hpp"
#include "support/surfaces.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

// std::normal_distribution (implementation-defined) rather than test::with_noise: on this
// sample flips and patches mend every fold after translation back; on test::with_noise's one
// fold-over is left to them, the case TranslationBack.NeverAddsAFold covers.
std::vector<Vec3> with_noise(std::vector<Vec3> points, double sigma, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, sigma);
  for (Vec3& p : points) p += Vec3{g(rng), g(rng), g(rng)};
  return points;
}

std::vector<Vec3> grid_points(const DiskGrid& g) {
  std::vector<Vec3> out(g.size());
  for (std::size_t r = 0; r < g.size(); ++r) out[r] = g.position(g.record(r));
  return out;
}

double rms_to_sphere(const std::vector<Vec3>& points) { return test::rms_distance_to_sphere(points, {}, 1.0); }

/// Area-uniform samples of the surface of the cube [-1, 1]^3 (six faces).
std::vector<Vec3> cube_surface(std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Vec3> p;
  for (std::size_t i = 0; i < n; ++i) {
    const double a = u(rng), b = u(rng), side = i % 2 ? 1.0 : -1.0;
    switch ((i / 2) % 3) {
      case 0: p.push_back({side, a, b}); break;
      case 1: p.push_back({a, side, b}); break;
      default: p.push_back({a, b, side}); break;
    }
  }
  return p;
}

struct LogCapture {  // spdlog's output while alive
  std::ostringstream text;
  std::shared_ptr<spdlog::logger> previous = spdlog::default_logger();
  LogCapture() {
    spdlog::set_default_logger(std::make_shared<spdlog::logger>("capture", std::make_shared<spdlog::sinks::ostream_sink_mt>(text)));
  }
  ~LogCapture() { spdlog::set_default_logger(previous); }
};

TEST(NormalDenoising, CutsTheNoiseOfASphereThreefoldAndReconstructsIt) {
  test::TempDir dir("denoise_normal");
  const std::vector<Vec3> noisy = with_noise(test::sphere_uniform(30000, 1.0, {}, 3), 0.005, 4);
  const DiskGrid grid = DiskGrid::build(test::to_point_cloud(noisy), dir.path());
  DenoiseParams params;
  params.method = DenoiseMethod::normal;  // k = 20, 2 iterations by default
  DenoiseStats stats;
  const DiskGrid denoised = denoise(grid, dir / "pre", params, {}, 2, &stats);
  ASSERT_EQ(denoised.size(), noisy.size());
  const double before = rms_to_sphere(noisy), after = rms_to_sphere(grid_points(denoised));
  EXPECT_GT(before / after, 3.0) << "RMS " << before << " -> " << after;
  EXPECT_EQ(stats.iterations, 2);

  const Mesh mesh = test::reconstruct(grid_points(denoised));
  const Topology t = analyze_topology(mesh);
  test::expect_closed_oriented_manifold(t, 2);
  EXPECT_EQ(t.genus(), 0);
}

/// Normal denoising + translation back through the file pipeline; the mesh as written.
Mesh denoised_and_translated_back(const std::vector<Vec3>& points, const test::TempDir& dir, Report& report) {
  test::write_xyz(dir / "in.xyz", points);
  Config config;
  config.denoise.method = DenoiseMethod::normal;
  config.denoise.translate_back = true;
  reconstruct_file(dir / "in.xyz", dir / "out.ply", config, report);
  test::expect_file_vertices_are(dir / "out.ply", points);
  return read_mesh(dir / "out.ply");
}

TEST(NormalDenoising, TranslatedBackTheMeshGoesThroughTheNoisyPoints) {
  test::TempDir dir("denoise_back");
  const std::vector<Vec3> noisy = with_noise(test::sphere_uniform(20000, 1.0, {}, 5), 0.005, 6);
  Report report;
  const Mesh mesh = denoised_and_translated_back(noisy, dir, report);
  ASSERT_EQ(mesh.vertices.size(), noisy.size());
  test::expect_closed_oriented_manifold(analyze_topology(mesh), 2);
  const double flipped = report.count("translate_back", "flipped_triangles");
  EXPECT_GE(flipped, 0.0);
  EXPECT_LT(flipped, 0.01 * static_cast<double>(mesh.triangles.size())) << "very few flip when moved back";
  // Moving 20k vertices back by 20% of their spacing folds 172 triangles; flips mend most,
  // re-triangulated patches the rest.
  EXPECT_GT(report.count("translate_back", "fold_overs"), report.count("translate_back", "fold_overs_after_flips"));
  EXPECT_EQ(report.count("translate_back", "fold_overs_left"), 0.0);
  EXPECT_EQ(test::count_fold_overs(mesh), 0u);
}

TEST(TranslationBack, NeverAddsAFoldVerticesThatWouldFoldStayDenoised) {
  test::TempDir dir("denoise_back_fold");
  // A sample on which flips and patches leave one fold-over after moving back.
  const std::vector<Vec3> noisy = test::with_noise(test::sphere_uniform(20000, 1.0, {}, 5), 0.005, 6);
  test::write_xyz(dir / "in.xyz", noisy);
  Config config;
  config.denoise.method = DenoiseMethod::normal;
  config.denoise.translate_back = true;
  Report report;
  reconstruct_file(dir / "in.xyz", dir / "out.ply", config, report);
  const Mesh mesh = read_mesh(dir / "out.ply");
  ASSERT_EQ(mesh.vertices.size(), noisy.size());
  test::expect_closed_oriented_manifold(analyze_topology(mesh), 2);
  EXPECT_EQ(test::count_fold_overs(mesh), 0u) << "no fold added by moving back";
  EXPECT_LE(report.count("translate_back", "fold_overs_final"), report.count("translate_back", "fold_overs_reconstructed"));
  // The vertices not on their input point are exactly the ones kept denoised, a few.
  const std::set<std::tuple<double, double, double>> input = [&] {
    std::set<std::tuple<double, double, double>> s;
    for (const Vec3& p : noisy) s.insert({p.x, p.y, p.z});
    return s;
  }();
  std::size_t off_input = 0;
  for (const Vec3& p : read_points(dir / "out.ply").positions) off_input += input.count({p.x, p.y, p.z}) == 0;
  const double kept = report.count("translate_back", "kept_denoised");
  EXPECT_EQ(static_cast<double>(off_input), kept);
  EXPECT_LT(kept, 0.02 * static_cast<double>(noisy.size()));
}

TEST(LaplaceDenoising, ShrinkageIsSmallAndMoreIterationsClusterWithAWarning) {
  test::TempDir dir("denoise_laplace");
  const std::vector<Vec3> clean = test::sphere_uniform(20000, 1.0, {}, 7);
  const DiskGrid grid = DiskGrid::build(test::to_point_cloud(clean), dir.path());
  const auto mean_radius = [](const std::vector<Vec3>& p) {
    double s = 0;
    for (const Vec3& v : p) s += norm(v);
    return s / static_cast<double>(p.size());
  };
  /// Coefficient of variation of the nearest-neighbour distances: higher = more clustered.
  const auto clustering = [](const DiskGrid& g) {
    double s = 0, s2 = 0;
    for (std::size_t r = 0; r < g.size(); r += 7) {
      const auto nn = g.knn(g.position(g.record(r)), 2);
      const double d = norm(g.position(g.record(nn[0] == r ? nn[1] : nn[0])) - g.position(g.record(r)));
      s += d, s2 += d * d;
    }
    const double n = static_cast<double>((g.size() + 6) / 7), mean = s / n;
    return std::sqrt(s2 / n - mean * mean) / mean;
  };
  DenoiseParams one;
  one.method = DenoiseMethod::laplace;
  const DiskGrid once = denoise(grid, dir / "once", one, {}, 2);
  const double shrink = 1 - mean_radius(grid_points(once));
  EXPECT_GT(shrink, 0.0) << "Laplace moves points to the inside of a convex surface";
  EXPECT_LT(shrink, 0.005) << "k = 20 on 20k points: the centroid lies within a fraction of the spacing";
  {  // no two points land on one spot (they would be merged and lose their vertex)
    std::vector<Vec3> moved = grid_points(once);
    std::sort(moved.begin(), moved.end(), [](const Vec3& a, const Vec3& b) {
      return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z);
    });
    EXPECT_EQ(std::adjacent_find(moved.begin(), moved.end(), [](const Vec3& a, const Vec3& b) { return a == b; }),
              moved.end());
  }

  DenoiseParams three = one;
  three.iterations = 3;
  LogCapture log;
  const DiskGrid thrice = denoise(grid, dir / "thrice", three, {}, 2);
  EXPECT_NE(log.text.str().find("Laplace iterations"), std::string::npos) << log.text.str();
  EXPECT_GT(1 - mean_radius(grid_points(thrice)), shrink);
  EXPECT_GT(clustering(thrice), clustering(once)) << "more iterations cluster the points (7.2.1)";
}

TEST(Outliers, UniformOutliersAroundAScanAreRemovedAndTheSurfaceKept) {
  for (const OutlierMethod method : {OutlierMethod::statistical, OutlierMethod::radius}) {
    test::TempDir dir("outliers");
    std::vector<Vec3> points = test::sphere_uniform(100000, 1.0, {}, 8);
    const std::size_t surface = points.size();
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> u(-1, 1);
    for (std::size_t i = 0; i < surface / 100; ++i) points.push_back({u(rng), u(rng), u(rng)});  // in the bbox
    const DiskGrid grid = DiskGrid::build(test::to_point_cloud(points), dir.path());
    OutlierParams params;
    params.method = method;
    OutlierStats stats;
    const DiskGrid kept = remove_outliers(grid, dir / "pre", params, {}, 2, &stats);
    std::size_t surface_kept = 0, outliers_kept = 0;
    for (std::size_t r = 0; r < kept.size(); ++r) (kept.record(r).index < surface ? surface_kept : outliers_kept)++;
    const std::size_t outliers = points.size() - surface;
    // Radius search cannot tell outliers within about the radius of the surface from it:
    // 93.5% measured here, statistical 100%.
    const std::size_t wanted = method == OutlierMethod::statistical ? 95 : 90;
    EXPECT_GE(outliers - outliers_kept, outliers * wanted / 100) << "method " << static_cast<int>(method);
    EXPECT_GE(surface_kept, surface * 99 / 100) << "method " << static_cast<int>(method);
    EXPECT_EQ(stats.removed, points.size() - kept.size());
  }
}

TEST(TranslateBack, ACubeWithSharpEdgesGoesThroughItsOriginalPoints) {
  test::TempDir dir("cube_back");
  const std::vector<Vec3> cube = cube_surface(24000, 10);
  Report report;
  const Mesh mesh = denoised_and_translated_back(cube, dir, report);
  EXPECT_EQ(mesh.vertices.size(), cube.size());
  // A closed oriented manifold of genus 0 (the hole ear cutting leaves at a corner, where
  // both diagonals of its last quad exist, is closed by re-triangulating the patch around).
  test::expect_closed_oriented_manifold(analyze_topology(mesh), 2);
  EXPECT_EQ(report.count("translate_back", "fold_overs_left"), 0.0);
  EXPECT_EQ(test::count_fold_overs(mesh), 0u);
  for (const Vec3& v : mesh.vertices) {  // every vertex on the cube's surface, as sampled
    const Vec3 p = mesh.origin + v;
    EXPECT_NEAR(std::max({std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)}), 1.0, 1e-12);
  }
}

TEST(Preprocess, TheOrderKeyNamesItsStepsAndRejectsOthers) {
  test::TempDir dir("preprocess_order");
  const DiskGrid grid = DiskGrid::build(test::to_point_cloud(test::sphere_uniform(2000, 1.0, {}, 11)), dir.path());
  Config config;
  Report report;
  EXPECT_FALSE(preprocess(grid, dir.path(), config, 2, report).has_value())
      << "the defaults (auto) leave a clean sample as it is";
  config.outliers.method = OutlierMethod::none;
  config.denoise.method = DenoiseMethod::none;
  EXPECT_FALSE(preprocess(grid, dir.path(), config, 2, report).has_value()) << "nothing switched on";
  report = {};
  config.outliers.method = OutlierMethod::statistical;
  config.denoise.method = DenoiseMethod::laplace;
  config.preprocess.order = {"denoise", "outliers"};
  const auto out = preprocess(grid, dir.path(), config, 2, report);
  ASSERT_TRUE(out.has_value());
  ASSERT_GE(report.stages.size(), 2u);
  EXPECT_EQ(report.stages[0].name, "denoise");
  EXPECT_EQ(report.stages[1].name, "outliers");
  config.preprocess.order = {"smooth"};
  EXPECT_THROW(preprocess(grid, dir.path(), config, 2, report), Error);
}

}  // namespace
}  // namespace crust
