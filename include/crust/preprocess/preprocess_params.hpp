// Parameters of the point preprocessing (thesis 5.5, 7.2): outlier removal and denoising,
// run on the grid before decimation, in the order of `order`.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace crust {

// automatic: the default; looks at the data first (noise_analysis.hpp) and leaves clean
// input untouched.
enum class OutlierMethod { none, automatic, statistical, radius, local };
enum class DenoiseMethod { none, automatic, laplace, normal, jet };

struct OutlierParams {
  OutlierMethod method = OutlierMethod::automatic;
  std::size_t k = 8;              // statistical: neighbours of the mean distance
  double std_ratio = 3.0;         // statistical: removed above mean + std_ratio * sigma (of the inliers)
  double radius = 0;              // radius: search radius; 0 = 4 x the mean neighbour distance
  std::size_t min_neighbours = 4; // radius: removed with fewer neighbours within the radius
  // local and automatic: removed when the mean distance to the k nearest neighbours is above
  // this many times the median of the same distance of those neighbours (relative to the
  // local density, so sparse regions stay; isolated stray points score 50-100, clean meshes'
  // vertices at most 11 on CGAL's mannequin-devil).
  double local_ratio = 16.0;
};

struct DenoiseParams {
  DenoiseMethod method = DenoiseMethod::automatic;
  std::size_t k = 20;
  int iterations = 0;             // 0 = the method's default: laplace 1, normal 2, jet 2, automatic up to 4
  // automatic (noise_analysis.hpp): a region is noisy when the median jet residual (relative
  // to the spacing) of its samples is above noisy_residual and its deviations behave as noise:
  // the quadric keeps at least noise_plane_fraction of what pure noise keeps of the plane's
  // residual (0.913 for k = 20; clean meshes' vertices and samples measured 0.24-0.72, noisy
  // samples, merged scans, frames and lidar 0.86-0.95), and its residual over 2k neighbours is
  // at most noise_scale_factor times pure noise's growth over k (1.093; clean 1.38-2.28,
  // noisy 1.09-1.26). Its points are then jet-denoised, leaving points whose own residual is
  // below target_residual, until the median of the noisy regions falls below target_residual.
  double noisy_residual = 0.05;
  double noise_plane_fraction = 0.88;
  double noise_scale_factor = 1.2;
  double target_residual = 0.01;
  // automatic: below this many points nothing is denoised. A shape sampled too sparsely for
  // its detail is noise to every neighbourhood statistic (CGAL's Chinese dragon, camel and
  // elephant decimated to 2,000 vertices and fewer; the 3,000-point Warsaw lidar, F@0.5% 0.29
  // denoised against 0.50), while sensor scans have hundreds of thousands.
  std::size_t min_points = 5000;
  bool translate_back = false;    // vertices back to the input points after reconstruction (7.2.2)
};

struct PreprocessParams {
  std::vector<std::string> order{"outliers", "denoise"};  // the steps, in this order
};

}  // namespace crust
