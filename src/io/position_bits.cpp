// The position quantization a mesh needs (position_bits.hpp).
#include "io/position_bits.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <unordered_set>
#include <vector>

#include <spdlog/spdlog.h>

#include "io/position_key.hpp"

namespace crust::io {
namespace {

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

/// Positions that share a quantized position with an earlier one, at `bits`.
std::size_t collisions(const std::vector<Vec3>& positions, const Vec3& low, double range, int bits) {
  const double scale = static_cast<double>((std::uint64_t{1} << bits) - 1) / range;
  std::unordered_set<PositionKey, PositionKeyHash> seen;
  seen.reserve(positions.size());
  std::size_t shared = 0;
  for (const Vec3& p : positions) {
    const Vec3 d = p - low;
    const PositionKey key{static_cast<std::uint64_t>(std::floor(d.x * scale + 0.5)),
                                           static_cast<std::uint64_t>(std::floor(d.y * scale + 0.5)),
                                           static_cast<std::uint64_t>(std::floor(d.z * scale + 0.5))};
    shared += !seen.insert(key).second;
  }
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
  int need = bits;
  for (std::size_t shared = at_configured; shared > 0 && need < 30;) shared = collisions(positions, b.min, range, ++need);
  if (need > bits)
    spdlog::info("{}: positions quantized with {} bits instead of output.draco_position_bits = {}: at {} bits, {} "
                 "vertices would share their quantized position with another (degenerate triangles)",
                 file, need, bits, bits, at_configured);
  return need;
}

}  // namespace crust::io
