// Noise or detail, region by region, from jet fits on a sample (noise_analysis.hpp).
#include "crust/preprocess/noise_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>

#include "crust/util/error.hpp"
#include "crust/util/morton.hpp"
#include "preprocess/jet_fit.hpp"

namespace crust {

namespace {

constexpr std::size_t kSamplesPerRegion = 50;
constexpr std::size_t kMinRegionSamples = 20;
// Sensor noise is a property of the acquisition: it covers a scan, or each scan of a merged
// set, not a few of its regions. Noise-like regions among mostly coherent ones are thin parts
// whose two sides are within one neighbourhood (CGAL's lion-head: 1 of 23 regions, the
// bunny's 8k-vertex mesh: its ears, 1 of 48), which the jet step would fold into one sheet.
constexpr double kMinNoisyShare = 0.25;

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const auto at = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(at), v.end());
  return v[at];
}

struct Sample {
  std::uint64_t region = 0;
  Vec3 at;
  double residual = 0, spacing = 0, plane_ratio = 0, scale_ratio = 0;
  bool ratios = false;
};

struct Medians {
  std::size_t count = 0;
  double residual = 0, p90 = 0, spacing = 0, plane_ratio = 0, scale_ratio = 0;
};

Medians medians(const Sample* first, const Sample* last) {
  std::vector<double> residual, spacing, plane, scale;
  for (const Sample* s = first; s != last; ++s) {
    residual.push_back(s->residual), spacing.push_back(s->spacing);
    if (s->ratios) plane.push_back(s->plane_ratio), scale.push_back(s->scale_ratio);
  }
  return {residual.size(), quantile(residual, 0.5), quantile(residual, 0.9), quantile(spacing, 0.5),
          quantile(plane, 0.5), quantile(scale, 0.5)};
}

/// Noise wider than the spacing fills a slab, whose k nearest grow as a ball (k^(1/3): 1.26
/// times noise's growth): there the quadric's share alone, close to noise's, decides.
bool noise_like(double residual, double plane_ratio, double scale_ratio, const DenoiseParams& params,
                double noise_plane, double noise_scale) {
  if (!(residual > params.noisy_residual)) return false;
  if (plane_ratio >= (1 + params.noise_plane_fraction) / 2 * noise_plane) return true;
  return plane_ratio >= params.noise_plane_fraction * noise_plane && scale_ratio <= params.noise_scale_factor * noise_scale;
}

/// The region side: cubes of about (occupied cells / regions) cells on a surface.
double region_size(const DiskGrid& grid, std::size_t regions) {
  const double cells_per_region = static_cast<double>(grid.cell_count()) / static_cast<double>(std::max<std::size_t>(regions, 1));
  const auto dims = grid.dims();
  const double most = static_cast<double>(std::max({dims[0], dims[1], dims[2]}));
  return grid.cell_size() * std::clamp(std::round(std::sqrt(cells_per_region)), 1.0, most);
}

}  // namespace

std::uint64_t NoiseRegions::key(const Vec3& p) const {
  if (!(size > 0)) return 0;
  std::uint32_t c[3];
  for (int a = 0; a < 3; ++a)
    c[a] = static_cast<std::uint32_t>(std::clamp(std::floor((p[a] - origin[a]) / size), 0.0, double((1 << 21) - 1)));
  return morton_code(c[0], c[1], c[2]);
}

bool NoiseRegions::is_noisy_key(std::uint64_t region) const {
  if (std::binary_search(noisy.begin(), noisy.end(), region)) return true;
  return std::binary_search(measured.begin(), measured.end(), region) ? false : noisy_elsewhere;
}

bool NoiseAnalysis::looks_like_noise(const DenoiseParams& params) const {
  return noise_like(median_residual, median_plane_ratio, median_scale_ratio, params, noise_plane_ratio,
                    noise_scale_ratio);
}

std::string NoiseRegions::bytes() const {
  std::string out;
  const auto put = [&out](const void* p, std::size_t n) { out.append(static_cast<const char*>(p), n); };
  const std::uint64_t counts[2] = {measured.size(), noisy.size()};
  const std::uint8_t elsewhere = noisy_elsewhere ? 1 : 0;
  put(&origin, sizeof origin), put(&size, sizeof size), put(&elsewhere, 1), put(&k, sizeof k), put(counts, sizeof counts);
  put(measured.data(), measured.size() * 8), put(noisy.data(), noisy.size() * 8);
  return out;
}

NoiseRegions NoiseRegions::from_bytes(const std::string& bytes) {
  NoiseRegions r;
  std::size_t at = 0;
  const auto get = [&](void* p, std::size_t n) {
    if (bytes.size() - at < n) throw std::logic_error("a noise region table cut short");
    std::memcpy(p, bytes.data() + at, n);
    at += n;
  };
  std::uint64_t counts[2];
  std::uint8_t elsewhere = 0;
  get(&r.origin, sizeof r.origin), get(&r.size, sizeof r.size), get(&elsewhere, 1), get(&r.k, sizeof r.k);
  get(counts, sizeof counts);
  r.noisy_elsewhere = elsewhere != 0;
  r.measured.resize(counts[0]), r.noisy.resize(counts[1]);
  get(r.measured.data(), counts[0] * 8), get(r.noisy.data(), counts[1] * 8);
  return r;
}

NoiseAnalysis analyse_noise(const DiskGrid& grid, const DenoiseParams& params, std::size_t max_samples,
                            const NoiseRegions* within) {
  const std::size_t n = grid.size(), k = params.k;
  if (max_samples == 0) max_samples = std::clamp<std::size_t>(n / 20, 300, 10000);
  const std::size_t stride = std::max<std::size_t>(1, (n + max_samples - 1) / std::max<std::size_t>(1, max_samples));
  const std::size_t count = (n + stride - 1) / stride;
  NoiseAnalysis a;
  a.noise_plane_ratio = neighbourhood::noise_plane_ratio(k);
  a.noise_scale_ratio = neighbourhood::noise_scale_ratio(k);
  NoiseRegions& table = a.table;
  if (within) {
    table = *within;
  } else {
    table.origin = grid.min_corner();
    table.size = region_size(grid, count / kSamplesPerRegion);
  }
  std::vector<neighbourhood::NoiseProbe> probes(count);
  tbb::parallel_for(std::size_t{0}, count, [&](std::size_t i) { probes[i] = neighbourhood::probe_noise(grid, i * stride, k); });
  std::vector<Sample> samples;
  for (std::size_t i = 0; i < count; ++i) {
    const neighbourhood::NoiseProbe& p = probes[i];
    const Vec3 at = grid.position(grid.record(i * stride));
    if (!p.fit.valid || (within && !within->is_noisy(at))) continue;
    samples.push_back({table.key(at), at, p.fit.residual, p.fit.spacing, p.plane_ratio, p.scale_ratio, p.valid});
  }
  const Medians all = medians(samples.data(), samples.data() + samples.size());
  a.sampled = all.count, a.median_residual = all.residual, a.p90_residual = all.p90, a.median_spacing = all.spacing;
  a.median_plane_ratio = all.plane_ratio, a.median_scale_ratio = all.scale_ratio;
  if (within) return a;
  const auto region_noisy = [&](const Medians& m) {
    return noise_like(m.residual, m.plane_ratio, m.scale_ratio, params, a.noise_plane_ratio, a.noise_scale_ratio);
  };
  table.noisy_elsewhere = a.looks_like_noise(params);
  std::sort(samples.begin(), samples.end(), [](const Sample& x, const Sample& y) { return x.region < y.region; });
  for (std::size_t first = 0; first < samples.size();) {
    std::size_t last = first;
    while (last < samples.size() && samples[last].region == samples[first].region) ++last;
    if (last - first >= kMinRegionSamples) {
      const Medians m = medians(samples.data() + first, samples.data() + last);
      table.measured.push_back(samples[first].region);
      const bool noisy = region_noisy(m);
      if (noisy) table.noisy.push_back(samples[first].region);
      spdlog::debug("analyse: region {} ({} samples): residual {:.3f}, plane ratio {:.3f}, scale ratio {:.3f}: {}",
                    samples[first].region, m.count, m.residual, m.plane_ratio, m.scale_ratio, noisy ? "noisy" : "clean");
    } else {
      a.unmeasured += last - first;
    }
    first = last;
  }
  a.regions = table.measured.size(), a.noise_like_regions = table.noisy.size();
  // (and one region of several is never enough: the bunny's 706-vertex mesh, 1 of 4)
  const bool few = static_cast<double>(table.noisy.size()) < kMinNoisyShare * static_cast<double>(a.regions) ||
                   (table.noisy.size() == 1 && a.regions > 1);
  if (few && !table.noisy_elsewhere) table.noisy.clear();
  a.noisy_regions = table.noisy.size();
  // The noisy regions' own growth says whether their noise is wider than the neighbourhood.
  std::vector<Sample> noisy;
  for (const Sample& s : samples)
    if (table.is_noisy_key(s.region)) noisy.push_back(s), a.noisy_bounds.extend(s.at);
  if (medians(noisy.data(), noisy.data() + noisy.size()).scale_ratio > params.noise_scale_factor * a.noise_scale_ratio)
    table.k = static_cast<std::uint32_t>(2 * k);
  a.noisy_fraction = samples.empty() ? 0.0 : static_cast<double>(noisy.size()) / static_cast<double>(samples.size());
  return a;
}

}  // namespace crust
