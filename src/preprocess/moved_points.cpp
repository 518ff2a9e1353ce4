// How far the denoising moved the points (moved_points.hpp).
#include "crust/preprocess/moved_points.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <vector>

namespace crust {

MovedPoints measure_moved_points(const DiskGrid& before, const DiskGrid& after, std::size_t max_samples) {
  MovedPoints m;
  const std::size_t n = after.size();
  if (n == 0 || max_samples == 0) return m;
  const std::size_t stride = (n + max_samples - 1) / max_samples;
  std::unordered_map<std::uint64_t, std::size_t> slot;  // file index -> sample
  std::vector<Vec3> now, was;
  for (std::size_t r = 0; r < n; r += stride) {
    slot.emplace(after.record(r).index, now.size());
    now.push_back(after.record(r).position());
  }
  was.assign(now.size(), Vec3{});
  std::vector<char> found(now.size(), 0);
  for (const GridRecord& rec : before.records()) {
    const auto it = slot.find(rec.index);
    if (it != slot.end()) was[it->second] = rec.position(), found[it->second] = 1;
  }
  std::vector<double> moves;
  for (std::size_t i = 0; i < now.size(); ++i) {
    if (!found[i]) continue;
    ++m.sampled;
    if (!(now[i] == was[i])) moves.push_back(norm(now[i] - was[i]));
  }
  if (m.sampled == 0) return m;
  m.moved_fraction = static_cast<double>(moves.size()) / static_cast<double>(m.sampled);
  m.points_moved = stride == 1 ? static_cast<double>(moves.size()) : std::round(m.moved_fraction * static_cast<double>(n));
  if (moves.empty()) return m;
  std::sort(moves.begin(), moves.end());
  m.median_move = moves[moves.size() / 2];
  m.p90_move = moves[std::min(moves.size() - 1, moves.size() * 9 / 10)];
  m.max_move = moves.back();
  return m;
}

}  // namespace crust
