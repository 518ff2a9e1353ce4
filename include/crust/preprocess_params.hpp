// Parameters of the point preprocessing (thesis 5.5, 7.2): outlier removal and denoising,
// run on the grid before decimation, in the order of `order`.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace crust {

enum class OutlierMethod { none, statistical, radius };
enum class DenoiseMethod { none, laplace, normal };

struct OutlierParams {
  OutlierMethod method = OutlierMethod::none;
  std::size_t k = 8;              // statistical: neighbours of the mean distance
  double std_ratio = 3.0;         // statistical: removed above mean + std_ratio * sigma (of the inliers)
  double radius = 0;              // radius: search radius; 0 = 4 x the mean neighbour distance
  std::size_t min_neighbours = 4; // radius: removed with fewer neighbours within the radius
};

struct DenoiseParams {
  DenoiseMethod method = DenoiseMethod::none;
  std::size_t k = 20;
  int iterations = 0;             // 0 = the method's default: laplace 1, normal 2
  bool translate_back = false;    // vertices back to the input points after reconstruction (7.2.2)
};

struct PreprocessParams {
  std::vector<std::string> order{"outliers", "denoise"};  // the steps, in this order
};

}  // namespace crust
