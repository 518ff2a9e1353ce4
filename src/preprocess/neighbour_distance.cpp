// Mean neighbour distances, exact and bounded (neighbour_distance.hpp).
#include "preprocess/neighbour_distance.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <tbb/parallel_for.h>

namespace crust::neighbourhood {

double mean_neighbour_distance(const DiskGrid& g, std::size_t r, std::size_t k) {
  const Vec3 q = g.position(g.record(r));
  const std::vector<std::size_t> nn = g.knn(q, k + 1);
  double sum = 0;
  std::size_t n = 0;
  for (const std::size_t s : nn) {
    if (s == r) continue;
    sum += norm(g.position(g.record(s)) - q);
    ++n;
  }
  return n > 0 ? sum / static_cast<double>(n) : 0.0;
}

std::vector<std::size_t> bounded_above(const DiskGrid& g, std::size_t k, double floor) {
  const std::vector<float> bound = cell_distance_bounds(g, k);
  std::vector<std::size_t> records;
  for (std::size_t r = 0; r < bound.size(); ++r)
    if (bound[r] > floor) records.push_back(r);
  return records;
}

std::vector<float> cell_distance_bounds(const DiskGrid& g, std::size_t k, std::size_t cell_sample) {
  const std::size_t n = g.size();
  std::vector<float> bound(n, std::numeric_limits<float>::infinity());
  // Runs of records in one cell (records are stored cell by cell). Any k other points give
  // an upper bound, so a run that spans two cells or half a cell is still right.
  const Vec3 corner = g.min_corner();
  const double size = g.cell_size();
  const auto cell_of = [&](std::size_t r) {
    const Vec3 p = g.position(g.record(r)) - corner;
    return std::array<long, 3>{std::lround(std::floor(p.x / size)), std::lround(std::floor(p.y / size)),
                               std::lround(std::floor(p.z / size))};
  };
  std::vector<std::size_t> starts{0};
  std::array<long, 3> previous = n ? cell_of(0) : std::array<long, 3>{};
  for (std::size_t r = 1; r < n; ++r) {
    const std::array<long, 3> c = cell_of(r);
    if (c != previous) starts.push_back(r), previous = c;
  }
  starts.push_back(n);
  tbb::parallel_for(std::size_t{0}, starts.size() - 1, [&](std::size_t c) {
    const std::size_t first = starts[c], last = starts[c + 1], m = last - first;
    if (m < k + 1) return;
    const std::size_t stride = std::max<std::size_t>(1, m / cell_sample);
    std::vector<std::size_t> sample;
    for (std::size_t r = first; r < last; r += stride) sample.push_back(r);
    if (sample.size() < k + 1) return;
    std::vector<double> d(sample.size());
    for (std::size_t r = first; r < last; ++r) {
      const Vec3 p = g.position(g.record(r));
      std::size_t count = 0;
      for (const std::size_t s : sample)
        if (s != r) d[count++] = squared_norm(g.position(g.record(s)) - p);
      if (count < k) continue;
      std::partial_sort(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k), d.begin() + static_cast<std::ptrdiff_t>(count));
      double sum = 0;
      for (std::size_t i = 0; i < k; ++i) sum += std::sqrt(d[i]);
      bound[r] = static_cast<float>(sum / static_cast<double>(k) * (1 + 1e-6));  // float rounding: stay above
    }
  });
  return bound;
}

}  // namespace crust::neighbourhood
