// The automatic preprocessing (the defaults): clean input untouched, noisy input denoised,
// misaligned layers made one sheet, stray points and stray clusters removed, sparse regions kept.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "crust/grid/disk_grid.hpp"
#include "crust/io/mesh_io.hpp"
#include "crust/mesh/mesh_topology.hpp"
#include "crust/preprocess/noise_analysis.hpp"
#include "crust/pipeline/pipeline.hpp"
#include "crust/preprocess/preprocess.hpp"
#include "pipeline/preprocess_stage.hpp"
#include "crust/repair/stray_components.hpp"
#include "support/reconstruction_checks.hpp"
#include "support/surfaces.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

using test::with_noise;

double rms_to_sphere(const std::vector<Vec3>& points) { return test::rms_distance_to_sphere(points, {}, 1.0); }

/// A square [0, 1]^2 sampled twice, as two range scans that overlap: the second layer is
/// shifted by `offset` along z and jittered in the plane (misregistration).
std::vector<Vec3> two_layers(std::size_t n_per_layer, double offset, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Vec3> p;
  for (int layer = 0; layer < 2; ++layer)
    for (std::size_t i = 0; i < n_per_layer; ++i) p.push_back({u(rng), u(rng), layer * offset});
  return p;
}

Mesh reconstruct_via_file(const std::vector<Vec3>& points, const test::TempDir& dir, Report& report,
                          const Config& config = {}) {
  test::write_xyz(dir / "in.xyz", points);
  reconstruct_file(dir / "in.xyz", dir / "out.ply", config, report);
  return read_mesh(dir / "out.ply");
}

TEST(NoiseAnalysis, CleanSamplesAndMeshVerticesScoreLowNoisyOnesHigh) {
  test::TempDir dir("noise_analysis");
  const std::vector<Vec3> clean = test::sphere_uniform(20000, 1.0, {}, 3);
  const double spacing = std::sqrt(4 * M_PI / 20000);
  std::filesystem::create_directories(dir / "clean");
  std::filesystem::create_directories(dir / "noisy");
  std::filesystem::create_directories(dir / "bunny");
  const DiskGrid clean_grid = DiskGrid::build(test::to_point_cloud(clean), dir / "clean");
  const DiskGrid noisy_grid = DiskGrid::build(test::to_point_cloud(with_noise(clean, 0.3 * spacing, 4)), dir / "noisy");
  const DenoiseParams params;
  const NoiseAnalysis a = analyse_noise(clean_grid, params);
  const NoiseAnalysis b = analyse_noise(noisy_grid, params);
  EXPECT_EQ(a.sampled, 1000u) << "every twentieth point of 20,000 by default";
  EXPECT_LT(a.median_residual, 0.3 * params.noisy_residual) << "a clean sphere is clean";
  EXPECT_GT(b.median_residual, 1.5 * params.noisy_residual) << "noise of 0.3 spacings is noise";
  EXPECT_NEAR(a.median_spacing, 2.4 * spacing, 1.0 * spacing) << "mean distance to 20 neighbours";
  // Sampling: at most the given number of points, the same answer to a few percent.
  const NoiseAnalysis sampled = analyse_noise(noisy_grid, params, 500);
  EXPECT_LE(sampled.sampled, 500u);
  EXPECT_NEAR(sampled.median_residual, b.median_residual, 0.1 * b.median_residual);
  if (const auto bunny = test::cgal_data_file("data/meshes/bunny00.off")) {
    const DiskGrid g = DiskGrid::build(read_points(*bunny), dir / "bunny");
    EXPECT_LT(analyse_noise(g, params).median_residual, params.noisy_residual) << "a real clean scan";
  }
}

TEST(AutoPreprocess, ACleanInputReachesTheReconstructionUnchanged) {
  test::TempDir dir("auto_clean");
  const std::vector<Vec3> clean = test::sphere_nonuniform(20000, 1.0, 7, 8.0);  // sparse and dense regions
  Report report;
  const Mesh mesh = reconstruct_via_file(clean, dir, report);
  EXPECT_EQ(report.count("analyse", "noisy"), 0.0);
  EXPECT_EQ(report.stage("denoise"), nullptr) << "nothing denoised";
  EXPECT_EQ(report.count("outliers", "removed"), 0.0) << "sparse regions are not outliers";
  test::expect_file_vertices_are(dir / "out.ply", clean);  // every point, exactly
  test::expect_closed_oriented_manifold(analyze_topology(mesh), 2);
}

TEST(AutoPreprocess, ANoisySphereIsDenoisedUntilItsResidualIsLow) {
  test::TempDir dir("auto_noisy");
  const std::size_t n = 20000;
  const double spacing = std::sqrt(4 * M_PI / static_cast<double>(n));
  const std::vector<Vec3> noisy = with_noise(test::sphere_uniform(n, 1.0, {}, 5), 0.3 * spacing, 6);
  std::filesystem::create_directories(dir / "in");
  const DiskGrid grid = DiskGrid::build(test::to_point_cloud(noisy), dir / "in");
  Report report;
  const std::optional<DiskGrid> out = auto_denoise(grid, dir / "out", DenoiseParams{}, GridParams{}, 2, report);
  ASSERT_TRUE(out.has_value()) << "noise was found";
  EXPECT_EQ(out->size(), n) << "denoising moves, never drops";
  std::vector<Vec3> moved(out->size());
  for (std::size_t r = 0; r < out->size(); ++r) moved[r] = out->position(out->record(r));
  EXPECT_LT(rms_to_sphere(moved), rms_to_sphere(noisy) / 3) << "closer to the true sphere";
  EXPECT_GT(report.count("denoise", "iterations"), 0.0);
  EXPECT_LT(report.count("denoise", "median_residual_after"), report.count("denoise", "median_residual_before") / 3);
  EXPECT_GT(report.count("denoise", "moves"), 0.5 * static_cast<double>(n));
}

TEST(AutoPreprocess, TwoMisalignedLayersOfOneSurfaceBecomeOneSheet) {
  test::TempDir dir("auto_layers");
  const std::size_t n = 8000;  // per layer
  const double spacing = 1.0 / std::sqrt(2.0 * n);
  const std::vector<Vec3> layers = two_layers(n, 0.5 * spacing, 9);
  Config none;
  none.denoise.method = DenoiseMethod::none;
  Report raw_report;
  const Mesh raw_mesh = reconstruct_via_file(layers, dir, raw_report, none);
  const Topology raw = analyze_topology(raw_mesh);
  Report report;
  const Mesh mesh = reconstruct_via_file(layers, dir, report);
  EXPECT_EQ(report.count("analyse", "noisy"), 1.0);
  const Topology t = analyze_topology(mesh);
  // raw, the layers leave holes where they cross (hole filling now closes them, crumpled:
  // folded triangles); denoised, they are one sheet
  EXPECT_GT(raw_report.count("hole_filling", "holes"), 10 * report.count("hole_filling", "holes") + 10)
      << "raw layers leave holes where they cross";
  EXPECT_LE(t.boundary_loops, raw.boundary_loops);
  EXPECT_LT(10 * test::count_fold_overs(mesh), test::count_fold_overs(raw_mesh) + 10);
  test::expect_open_oriented_manifold(t, 1);
  double worst = 0, sum = 0;
  for (const Vec3& v : mesh.vertices) {
    const double off = std::fabs((v + mesh.origin).z - 0.25 * spacing);  // from the middle of the layers
    worst = std::max(worst, off);
    sum += off * off;
  }
  EXPECT_LT(std::sqrt(sum / static_cast<double>(mesh.vertices.size())), 0.1 * spacing)
      << "the sheet lies between the layers (each is 0.25 spacings away)";
  EXPECT_LT(worst, 0.5 * spacing);
}

TEST(AutoPreprocess, StrayPointsAreRemovedSparseRegionsKept) {
  test::TempDir dir("auto_strays");
  std::vector<Vec3> points = test::sphere_nonuniform(20000, 1.0, 8, 10.0);
  const std::size_t surface = points.size();
  std::mt19937_64 rng(10);
  // Isolated stray points off the surface (as scanners leave them near what they see): 0.5 to
  // 1 radius above the dense half, far apart, so that their nearest neighbours are surface
  // points 16 times closer to theirs. (Strays bunched together are each other's
  // neighbours; those end up as stray components, see below.)
  std::uniform_real_distribution<double> u(0, 1);
  for (const Vec3& on : test::sphere_uniform(60, 1.0, {}, 13)) {
    if (on.z < 0.3 || points.size() - surface == 8) continue;
    points.push_back(on * (1.5 + 0.5 * u(rng)));
  }
  ASSERT_EQ(points.size() - surface, 8u);
  std::filesystem::create_directories(dir / "in");
  const DiskGrid grid = DiskGrid::build(test::to_point_cloud(points), dir / "in");
  const std::optional<DiskGrid> out =
      remove_local_outliers(grid, dir / "out", OutlierParams{}, GridParams{}, 2);
  ASSERT_TRUE(out.has_value());
  std::size_t surface_kept = 0, strays_kept = 0;
  for (const GridRecord& r : out->records()) (r.index < surface ? surface_kept : strays_kept) += 1;
  EXPECT_EQ(strays_kept, 0u) << "every stray point removed";
  EXPECT_EQ(surface_kept, surface) << "the sparse half of the sphere is not an outlier";
  // The global statistical rule removes sparse surface points (the reason for the local one).
  OutlierParams statistical;
  statistical.method = OutlierMethod::statistical;
  const DiskGrid s = remove_outliers(grid, dir / "stat", statistical, GridParams{}, 2);
  EXPECT_LT(s.size(), surface) << "statistical removal takes sparse surface points";
}

TEST(AutoPreprocess, OutliersScatteredThroughTheVolumeAreRemoved) {
  // 1% of the points uniform in a box around the sphere, as scanners' stray returns: they
  // are partly each other's neighbours (a small local ratio) but far from everything in a
  // neighbourhood that fills a volume.
  test::TempDir dir("auto_scattered");
  std::vector<Vec3> points = test::sphere_nonuniform(20000, 1.0, 14, 10.0);
  const std::size_t surface = points.size();
  std::mt19937_64 rng(15);
  std::uniform_real_distribution<double> u(-3, 3);
  while (points.size() < surface + 200) {
    const Vec3 p{u(rng), u(rng), u(rng)};
    if (norm(p) > 1.5) points.push_back(p);
  }
  std::filesystem::create_directories(dir / "in");
  const DiskGrid grid = DiskGrid::build(test::to_point_cloud(points), dir / "in");
  const std::optional<DiskGrid> out = remove_local_outliers(grid, dir / "out", OutlierParams{}, GridParams{}, 2);
  ASSERT_TRUE(out.has_value());
  std::size_t surface_kept = 0, outliers_kept = 0;
  for (const GridRecord& r : out->records()) (r.index < surface ? surface_kept : outliers_kept) += 1;
  EXPECT_EQ(surface_kept, surface) << "no surface point, the sparse half included";
  EXPECT_LE(outliers_kept, 10u) << "at least 95% of the scattered outliers removed";
}

TEST(StrayComponents, ASmallClusterBesideTheSurfaceIsRemovedAndCounted) {
  test::TempDir dir("stray_cluster");
  std::vector<Vec3> points = test::sphere_uniform(5000, 1.0, {}, 11);
  for (const Vec3& p : test::sphere_uniform(12, 0.05, {3, 0, 0}, 12)) points.push_back(p);  // a tiny blob
  Config config;
  config.outliers.method = OutlierMethod::none;  // the blob's points are not isolated anyway
  Report report;
  const Mesh mesh = reconstruct_via_file(points, dir, report, config);
  EXPECT_EQ(report.count("stray_components", "removed"), 1.0);
  EXPECT_EQ(report.count("stray_components", "stray_points"), 12.0);
  test::expect_closed_oriented_manifold(analyze_topology(mesh), 2);
  EXPECT_EQ(mesh.vertices.size(), 5000u);
  // Switched off, the blob stays as a second component.
  config.repair.stray_component_vertices = 0;
  Report kept;
  EXPECT_EQ(analyze_topology(reconstruct_via_file(points, dir, kept, config)).components, 2u);
}

TEST(StrayComponents, NeverRemovesComponentsOfComparableSize) {
  // Two equal spheres: neither is 10 times the other, both stay; a lone small mesh stays too.
  std::vector<Triangle> tris{{0, 1, 2}, {0, 2, 3}, {4, 5, 6}, {4, 6, 7}};
  const StrayComponentStats s = remove_stray_components(tris, 8, 32);
  EXPECT_EQ(s.components, 2u);
  EXPECT_EQ(s.removed, 0u);
  EXPECT_EQ(tris.size(), 4u);
}

TEST(StrayComponents, ASparseComponentOfScatteredPointsIsStrayWhateverItsSize) {
  // a grid of 100 x 100 points at spacing 1 (a surface) and one of 8 x 8 at spacing 20 (64
  // vertices: more than 32, but outliers triangulated among themselves, 20 times as sparse)
  std::vector<Vec3> points;
  std::vector<Triangle> tris;
  const auto add_grid = [&](int n, double step, double z) {
    const auto first = static_cast<PointId>(points.size());
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) points.push_back({i * step, j * step, z});
    for (int i = 0; i + 1 < n; ++i)
      for (int j = 0; j + 1 < n; ++j) {
        const auto at = [&](int a, int b) { return static_cast<PointId>(first + a * n + b); };
        tris.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
        tris.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
      }
  };
  add_grid(100, 1.0, 0);
  add_grid(8, 20.0, 500);
  std::vector<Triangle> without_points = tris;
  EXPECT_EQ(remove_stray_components(without_points, points.size(), 32).removed, 0u) << "64 vertices: not by size";
  std::vector<PointId> stray;
  const StrayComponentStats s = remove_stray_components(tris, points.size(), 32, &stray, &points);
  EXPECT_EQ(s.removed, 1u);
  EXPECT_EQ(s.vertices, 64u);
  EXPECT_EQ(tris.size(), 2u * 99 * 99);
  // as dense as the surface, the same small grid stays
  points.resize(10000);
  tris.clear();
  add_grid(100, 1.0, 0);
  add_grid(8, 1.0, 500);
  EXPECT_EQ(remove_stray_components(tris, points.size(), 32, nullptr, &points).removed, 0u);
}

}  // namespace
}  // namespace crust
