// Internal: the 2-jet (osculating quadric) of a point's neighbourhood, the measure of noise
// of the automatic preprocessing and the projection of jet denoising.
#pragma once

#include <cstddef>

#include "crust/grid/disk_grid.hpp"

namespace crust::neighbourhood {

struct JetFit {
  /// RMS distance of the neighbours from the fitted quadric, relative to their mean distance
  /// from the point (the local spacing): about 0.01-0.07 on clean scans and meshes' vertices
  /// (a quadric follows the curvature a plane does not), 0.14-0.35 on raw merged range scans
  /// and noisy samples. Sharp edges and corners also score high, on a few points.
  double residual = 0;
  double spacing = 0;   // mean distance to the k nearest neighbours
  Vec3 projected;       // the point moved along the normal onto the quadric
  bool valid = false;   // false with fewer than 10 distinct neighbours
};

/// Fits w = a u^2 + b uv + c v^2 + d u + e v + f over record r and its k nearest neighbours,
/// in the frame of their covariance (w along the smallest-eigenvalue direction).
JetFit fit_jet(const DiskGrid& grid, std::size_t r, std::size_t k);

}  // namespace crust::neighbourhood
