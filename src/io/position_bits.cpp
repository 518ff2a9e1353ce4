// The position quantization a mesh needs (position_bits.hpp).
#include "io/position_bits.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include "io/position_key.hpp"

namespace crust::io {
namespace {

constexpr int kMaxBits = 30;  // Draco's

/// The mesh's distinct vertex positions (relative to its origin: quantization only sees
/// differences).
std::vector<Vec3> distinct_positions(const Mesh& mesh) {
  std::vector<Vec3> out = mesh.vertices;
  std::sort(out.begin(), out.end(), [](const Vec3& a, const Vec3& b) {
    return a.x != b.x ? a.x < b.x : a.y != b.y ? a.y < b.y : a.z < b.z;
  });
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

/// Positions that share a quantized position with an earlier one, at `bits` (the keys
/// sorted in parallel: a hash set of 10M keys took 2 s and 480 MB per candidate).
std::size_t collisions(const std::vector<Vec3>& positions, const Vec3& low, double range, int bits) {
  const double scale = static_cast<double>((std::uint64_t{1} << bits) - 1) / range;
  std::vector<PositionKey> keys(positions.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, positions.size()), [&](const auto& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i) {
      const Vec3 d = positions[i] - low;
      keys[i] = {static_cast<std::uint64_t>(std::floor(d.x * scale + 0.5)),
                 static_cast<std::uint64_t>(std::floor(d.y * scale + 0.5)),
                 static_cast<std::uint64_t>(std::floor(d.z * scale + 0.5))};
    }
  });
  tbb::parallel_sort(keys.begin(), keys.end());
  std::size_t shared = 0;
  for (std::size_t i = 1; i < keys.size(); ++i) shared += keys[i] == keys[i - 1];
  return shared;
}

}  // namespace

int collision_free_position_bits(const Mesh& mesh, int bits, const std::string& file) {
  const std::vector<Vec3> positions = distinct_positions(mesh);
  if (positions.size() < 2) return bits;
  Bounds b;
  for (const Vec3& p : positions) b.extend(p);
  const Vec3 size = b.max - b.min;
  const double range = std::max({size.x, size.y, size.z});
  if (!(range > 0)) return bits;
  const std::size_t at_configured = collisions(positions, b.min, range, bits);
  // The fewest bits without a collision, by bisection between the configured bits (which
  // collide) and Draco's 30 (fewer collisions with every bit: 4 times fewer on a surface).
  int need = bits;
  if (at_configured > 0 && bits < kMaxBits) {
    int low = bits, high = kMaxBits;
    if (collisions(positions, b.min, range, high) == 0) {
      while (high - low > 1) {
        const int mid = (low + high) / 2;
        (collisions(positions, b.min, range, mid) == 0 ? high : low) = mid;
      }
    }
    need = high;
  }
  if (need > bits)
    spdlog::info("{}: positions quantized with {} bits instead of output.draco_position_bits = {}: at {} bits, {} "
                 "vertices would share their quantized position with another (degenerate triangles)",
                 file, need, bits, bits, at_configured);
  return need;
}

}  // namespace crust::io
