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

/// What tells noise from detail at record r (noise_analysis.hpp): its jet fit over k
/// neighbours, how much of the plane's residual the quadric explains, and how the quadric's
/// residual grows when the neighbourhood doubles.
struct NoiseProbe {
  JetFit fit;                 // over the k nearest neighbours
  double plane_ratio = 0;     // quadric residual / plane residual, both over the k nearest
  double scale_ratio = 0;     // absolute quadric residual over 2k / over k neighbours
  bool valid = false;         // both fits valid and the plane residual above rounding
};
NoiseProbe probe_noise(const DiskGrid& grid, std::size_t r, std::size_t k);

/// Of pure noise along the normal (independent, one sigma) fitted by least squares over m
/// points: the quadric (6 unknowns) keeps sqrt((m - 6) / (m - 3)) of a plane's (3) residual,
/// and its residual over 2k + 1 points is sqrt((2k - 5) / (2k + 1) * (k + 1) / (k - 5)) of
/// that over k + 1. Clean detail gives less and more: a quadric follows curvature, and a
/// larger neighbourhood holds more of the shape it cannot follow.
double noise_plane_ratio(std::size_t k);
double noise_scale_ratio(std::size_t k);

}  // namespace crust::neighbourhood
