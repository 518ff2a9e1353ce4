// What the automatic preprocessing looks at before it touches any point: whether the
// deviations of the points from smooth local fits are noise or detail, region by region.
//
// Noise is incoherent: a quadric explains little more of it than a plane does, and its
// residual does not grow when the neighbourhood doubles (jet_fit.hpp gives what pure noise
// gives for k neighbours). Detail and curvature are coherent: the quadric follows much of what
// the plane misses, and a larger neighbourhood holds more of the shape than it can follow.
// Misaligned layers of merged scans look like noise (a quadric cannot follow two sheets).
// A region is noisy when its median residual is above denoise.noisy_residual and its median
// ratios are noise-like (DenoiseParams), and when such regions are at least a quarter of
// those measured (sensor noise covers a scan; a few noise-like regions are thin parts whose
// two sides share a neighbourhood). The thesis's methods ignore all this.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "crust/grid/disk_grid.hpp"
#include "crust/preprocess/preprocess_params.hpp"

namespace crust {

/// Cubes of side `size` from `origin` (absolute), keyed by the Morton code of their
/// coordinates: which were measured and found noisy. Any later grid of the same points (a
/// denoising iteration's) is looked up by position.
struct NoiseRegions {
  Vec3 origin;
  double size = 0;                     // 0: no regions, every point by `noisy_elsewhere`
  std::vector<std::uint64_t> measured;  // sorted: regions decided by their own samples
  std::vector<std::uint64_t> noisy;     // sorted, within measured
  bool noisy_elsewhere = false;         // the whole input's decision, for the other regions
  std::uint32_t k = 0;                  // the jet step's neighbours; 0: denoise.k (see analyse_noise)
  std::uint64_t key(const Vec3& p) const;
  bool is_noisy(const Vec3& p) const { return is_noisy_key(key(p)); }
  bool is_noisy_key(std::uint64_t region) const;
  /// For sending to the ranks of an MPI job (the same bytes back into the same table).
  std::string bytes() const;
  static NoiseRegions from_bytes(const std::string& bytes);
};

inline constexpr const char* kAxisMin[3] = {"noisy_min_x", "noisy_min_y", "noisy_min_z"};
inline constexpr const char* kAxisMax[3] = {"noisy_max_x", "noisy_max_y", "noisy_max_z"};

struct NoiseAnalysis {
  std::size_t sampled = 0;         // points whose neighbourhood was fitted
  double median_residual = 0;      // jet residual / spacing (JetFit::residual)
  double p90_residual = 0;
  double median_spacing = 0;       // mean distance to the k nearest neighbours
  double median_plane_ratio = 0;   // NoiseProbe::plane_ratio, and noise's (jet_fit.hpp)
  double median_scale_ratio = 0;   // NoiseProbe::scale_ratio
  double noise_plane_ratio = 0, noise_scale_ratio = 0;
  std::size_t regions = 0;         // decided by their own samples
  std::size_t noise_like_regions = 0;  // before the share rule (noise_analysis.cpp)
  std::size_t noisy_regions = 0;
  double noisy_fraction = 0;       // of the samples, in noisy regions
  std::size_t unmeasured = 0;      // samples in regions of too few to decide
  Bounds noisy_bounds;             // of the samples in noisy regions: where the points will move
  NoiseRegions table;
  bool noisy() const { return !table.noisy.empty() || table.noisy_elsewhere; }
  /// Whether the whole sample's medians are noise's (the rule each region is decided by).
  bool looks_like_noise(const DenoiseParams& params) const;
  template <class F>
  void each(F&& f) const {
    f("sampled", sampled), f("median_residual", median_residual), f("p90_residual", p90_residual);
    f("median_spacing", median_spacing), f("median_plane_ratio", median_plane_ratio);
    f("median_scale_ratio", median_scale_ratio), f("noise_plane_ratio", noise_plane_ratio);
    f("noise_scale_ratio", noise_scale_ratio), f("regions", regions), f("noise_like_regions", noise_like_regions);
    f("noisy_regions", noisy_regions);
    f("noisy_fraction", noisy_fraction), f("unmeasured_samples", unmeasured);
    if (!noisy_bounds.empty())
      for (int a = 0; a < 3; ++a) f(kAxisMin[a], noisy_bounds.min[a]), f(kAxisMax[a], noisy_bounds.max[a]);
  }
};

/// Probes the k = params.k nearest neighbours (and 2k) of at most `max_samples` records,
/// evenly spread over the grid's records (Morton order: spread over space), in parallel, and
/// decides region by region (regions of about 50 samples; one with fewer than 20 takes the
/// whole input's decision). With `within`, nothing is decided: the medians are those of the
/// samples in within's noisy regions (a denoising iteration's progress), the table is within.
/// `max_samples` 0: a twentieth of the points, at least 300 and at most 10,000 (the analysis
/// then costs a few percent of a clean input's run). Noise wider than the neighbourhood (its
/// residual grows over 2k more than noise_scale_factor times pure noise's) is denoised over
/// 2k neighbours (table.k): the bunny at 0.5% of the diagonal, F@0.5% 0.982 -> 0.992.
NoiseAnalysis analyse_noise(const DiskGrid& grid, const DenoiseParams& params, std::size_t max_samples = 0,
                            const NoiseRegions* within = nullptr);

}  // namespace crust
