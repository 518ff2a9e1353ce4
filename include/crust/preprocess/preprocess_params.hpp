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
  // automatic: the input is noisy when the median jet residual (relative to the spacing) of a
  // sample is above noisy_residual; it is then jet-denoised, leaving points whose own residual
  // is below target_residual, until the median falls below target_residual.
  double noisy_residual = 0.08;
  double target_residual = 0.01;
  bool translate_back = false;    // vertices back to the input points after reconstruction (7.2.2)
};

struct PreprocessParams {
  std::vector<std::string> order{"outliers", "denoise"};  // the steps, in this order
};

}  // namespace crust
