// Issue 37: the automatic analysis tells noise from detail by what noise is (a quadric explains
// little more of it than a plane, and its residual does not grow with the neighbourhood),
// region by region, and a run that moves points says how many and how far.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <vector>

#include "crust/grid/disk_grid.hpp"
#include "crust/io/mesh_io.hpp"
#include "crust/pipeline/pipeline.hpp"
#include "crust/preprocess/noise_analysis.hpp"
#include "pipeline/preprocess_stage.hpp"
#include "support/reconstruction_checks.hpp"
#include "support/surfaces.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

constexpr std::size_t kPoints = 20000;
const double kSpacing = std::sqrt(4 * M_PI / static_cast<double>(kPoints));

/// A unit sphere carrying bumps of wavelength `wavelength` spacings and amplitude a quarter
/// of it, its points exactly on that surface: clean detail at the scale of the sampling.
std::vector<Vec3> bumpy_sphere(double wavelength, std::uint64_t seed) {
  const double f = 2 * M_PI / (wavelength * kSpacing), amplitude = 0.25 * wavelength * kSpacing;
  std::vector<Vec3> points = test::sphere_uniform(kPoints, 1.0, {}, seed);
  for (Vec3& p : points) p = p * (1 + amplitude * std::sin(f * p.x) * std::sin(f * p.y + 0.3) * std::sin(f * p.z + 0.7));
  return points;
}

NoiseAnalysis analysed(const std::vector<Vec3>& points, const test::TempDir& dir, const char* name) {
  std::filesystem::create_directories(dir / name);
  return analyse_noise(DiskGrid::build(test::to_point_cloud(points), dir / name), DenoiseParams{});
}

TEST(NoiseOrDetail, CleanDetailAtTheSamplingScaleIsNotNoise) {
  const test::TempDir dir("noise_or_detail");
  const NoiseAnalysis detail = analysed(bumpy_sphere(6, 1), dir, "detail");
  // the residual alone (the rule of issue 14: above 0.08) called this noisy
  EXPECT_GT(detail.median_residual, 0.08);
  EXPECT_LT(detail.median_plane_ratio, 0.8 * detail.noise_plane_ratio) << "a quadric follows the bumps";
  EXPECT_GT(detail.median_scale_ratio, 1.3 * detail.noise_scale_ratio) << "more of them in a larger neighbourhood";
  EXPECT_FALSE(detail.noisy());
  EXPECT_GT(detail.regions, 5u);
  // the same surface with noise of 0.3 spacings is noise where the bumps do not dominate
  // (their amplitude is 1.5 spacings), and a smooth sphere with it is noise everywhere
  const NoiseAnalysis bumpy = analysed(test::with_noise(bumpy_sphere(6, 1), 0.3 * kSpacing, 2), dir, "bumpy");
  EXPECT_TRUE(bumpy.noisy());
  EXPECT_GE(3 * bumpy.noisy_regions, bumpy.regions);
  const NoiseAnalysis noisy =
      analysed(test::with_noise(test::sphere_uniform(kPoints, 1.0, {}, 1), 0.3 * kSpacing, 2), dir, "noisy");
  EXPECT_NEAR(noisy.median_plane_ratio, noisy.noise_plane_ratio, 0.04) << "what pure noise gives";
  EXPECT_NEAR(noisy.median_scale_ratio, noisy.noise_scale_ratio, 0.08) << "what pure noise gives";
  EXPECT_EQ(noisy.noisy_regions, noisy.regions);
}

TEST(NoiseOrDetail, OnlyTheNoisyHalfOfASphereIsDenoised) {
  const test::TempDir dir("noisy_half");
  std::vector<Vec3> points = test::sphere_uniform(kPoints, 1.0, {}, 3);
  const std::vector<Vec3> noisy = test::with_noise(points, 0.3 * kSpacing, 4);
  for (std::size_t i = 0; i < points.size(); ++i)
    if (points[i].z > 0) points[i] = noisy[i];
  std::filesystem::create_directories(dir / "in");
  const DiskGrid grid = DiskGrid::build(test::to_point_cloud(points), dir / "in");
  Report report;
  const std::optional<DiskGrid> out = auto_denoise(grid, dir / "out", DenoiseParams{}, GridParams{}, 2, report);
  ASSERT_TRUE(out.has_value());
  const double regions = report.count("analyse", "regions"), noisy_regions = report.count("analyse", "noisy_regions");
  EXPECT_GT(noisy_regions, 0.3 * regions);
  // where: the noisy regions' samples lie in the noisy half, within a region of the equator
  EXPECT_GT(report.count("analyse", "noisy_min_z"), -0.3);
  EXPECT_GT(report.count("analyse", "noisy_max_z"), 0.9);
  EXPECT_LT(noisy_regions, 0.7 * regions);
  std::size_t clean_moved = 0, clean_far = 0, noisy_moved = 0, noisy_far = 0;
  for (const GridRecord& r : out->records()) {
    const Vec3& was = points[r.index];
    const bool moved = !(r.position() == was);
    if (was.z < -0.25) clean_moved += moved, ++clean_far;  // a region or more from the noisy half
    if (was.z > 0.25) noisy_moved += moved, ++noisy_far;
  }
  EXPECT_EQ(clean_moved, 0u) << "of " << clean_far << " clean points well inside the clean half";
  EXPECT_GT(noisy_moved, 0.9 * static_cast<double>(noisy_far));
  // what was moved is said: the sampled count is exact below 100,000 points
  EXPECT_EQ(report.count("denoise", "moved_sampled"), static_cast<double>(kPoints));
  EXPECT_NEAR(report.count("denoise", "points_moved"), static_cast<double>(noisy_moved + clean_moved),
              0.3 * static_cast<double>(kPoints)) << "about half the points";
  EXPECT_GT(report.count("denoise", "median_move"), 0.1 * kSpacing);
  EXPECT_LT(report.count("denoise", "median_move"), 1.0 * kSpacing);
}

TEST(NoiseOrDetail, CleanMeshVerticesReachTheReconstructionExactly) {
  // CGAL's Chinese dragon (10k vertices: median jet residual 0.11, called noisy by the rule of
  // issue 14) and the decimated armadillo: every vertex is an input point, bit for bit
  for (const char* name : {"data/meshes/ChineseDragon-10kv.off", "data/meshes/armadillo.off"}) {
    const auto file = test::cgal_data_file(name);
    if (!file) GTEST_SKIP() << "libcgal-demo's data is not installed";
    const test::TempDir dir("clean_vertices");
    Report report;
    reconstruct_file(*file, dir / "out.ply", Config{}, report);
    EXPECT_EQ(report.count("analyse", "noisy"), 0.0) << name;
    EXPECT_EQ(report.stage("denoise"), nullptr) << name;
    const std::vector<Vec3> input = read_points(*file).positions;
    test::expect_file_vertices_are(dir / "out.ply", input);
  }
}

TEST(NoiseOrDetail, ARunThatDenoisesSaysHowManyPointsMovedInItsSummary) {
  const test::TempDir dir("moved_summary");
  const std::vector<Vec3> noisy = test::with_noise(test::sphere_uniform(kPoints, 1.0, {}, 5), 0.3 * kSpacing, 6);
  test::write_xyz(dir / "in.xyz", noisy);
  Report report;
  reconstruct_file(dir / "in.xyz", dir / "out.ply", Config{}, report);
  double moved = -1, median = -1;
  for (const auto& [key, value] : report.summary) {
    if (key == "points_moved") moved = value;
    if (key == "median_move") median = value;
  }
  EXPECT_GT(moved, 0.9 * static_cast<double>(kPoints));
  EXPECT_GT(median, 0.1 * kSpacing);
  EXPECT_LT(median, 1.0 * kSpacing);
}

TEST(NoiseOrDetail, TooFewPointsToTellAreLeftAsMeasured) {
  // 3,000 points of a sphere with noise of 0.3 spacings: noise to the analysis, but a shape
  // sampled this sparsely (CGAL's camel decimated to 2,000 vertices) would be too; with
  // denoise.min_points = 0 they are denoised
  const test::TempDir dir("too_few");
  const std::size_t n = 3000;
  const double spacing = std::sqrt(4 * M_PI / static_cast<double>(n));
  std::filesystem::create_directories(dir / "in");
  const DiskGrid grid = DiskGrid::build(
      test::to_point_cloud(test::with_noise(test::sphere_uniform(n, 1.0, {}, 7), 0.3 * spacing, 8)), dir / "in");
  Report report;
  EXPECT_FALSE(auto_denoise(grid, dir / "out", DenoiseParams{}, GridParams{}, 2, report).has_value());
  EXPECT_EQ(report.count("analyse", "noisy"), 0.0);
  EXPECT_GT(report.count("analyse", "noisy_regions"), 0.0) << "measured as noise all the same";
  DenoiseParams any;
  any.min_points = 0;
  Report denoised;
  EXPECT_TRUE(auto_denoise(grid, dir / "out2", any, GridParams{}, 2, denoised).has_value());
}

}  // namespace
}  // namespace crust
