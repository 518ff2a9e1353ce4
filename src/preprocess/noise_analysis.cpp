// The noise of a point set from jet fits on a sample (noise_analysis.hpp).
#include "crust/preprocess/noise_analysis.hpp"

#include <algorithm>
#include <vector>

#include <tbb/parallel_for.h>

#include "preprocess/jet_fit.hpp"

namespace crust {

namespace {

double quantile(std::vector<double>& v, double q) {
  if (v.empty()) return 0;
  const auto at = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(at), v.end());
  return v[at];
}

}  // namespace

NoiseAnalysis analyse_noise(const DiskGrid& grid, std::size_t k, std::size_t max_samples) {
  const std::size_t n = grid.size();
  const std::size_t stride = std::max<std::size_t>(1, (n + max_samples - 1) / std::max<std::size_t>(1, max_samples));
  const std::size_t samples = (n + stride - 1) / stride;
  std::vector<neighbourhood::JetFit> fits(samples);
  tbb::parallel_for(std::size_t{0}, samples, [&](std::size_t i) { fits[i] = neighbourhood::fit_jet(grid, i * stride, k); });
  std::vector<double> residual, spacing;
  for (const neighbourhood::JetFit& f : fits) {
    if (!f.valid) continue;
    residual.push_back(f.residual);
    spacing.push_back(f.spacing);
  }
  NoiseAnalysis a;
  a.sampled = residual.size();
  a.median_residual = quantile(residual, 0.5);
  a.p90_residual = quantile(residual, 0.9);
  a.median_spacing = quantile(spacing, 0.5);
  return a;
}

}  // namespace crust
