// Morton (Z-order) codes: a spatial order in which nearby points get nearby indices.
#pragma once

#include <cstdint>

#include "crust/util/types.hpp"

namespace crust {

/// Interleaves the low 21 bits of x, y and z (x in the lowest position).
inline std::uint64_t morton_code(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  const auto spread = [](std::uint64_t v) {
    v &= 0x1fffff;
    v = (v | v << 32) & 0x1f00000000ffffULL;
    v = (v | v << 16) & 0x1f0000ff0000ffULL;
    v = (v | v << 8) & 0x100f00f00f00f00fULL;
    v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
    v = (v | v << 2) & 0x1249249249249249ULL;
    return v;
  };
  return spread(x) | spread(y) << 1 | spread(z) << 2;
}

/// Morton code of p on a 2^21 grid over `bounds`.
inline std::uint64_t morton_code(const Vec3& p, const Bounds& bounds) {
  const Vec3 size = bounds.max - bounds.min;
  const double extent = std::fmax(size.x, std::fmax(size.y, size.z));
  const double scale = extent > 0 ? (double(1 << 21) - 1) / extent : 0.0;
  const auto q = [&](double v, double lo) { return static_cast<std::uint32_t>((v - lo) * scale); };
  return morton_code(q(p.x, bounds.min.x), q(p.y, bounds.min.y), q(p.z, bounds.min.z));
}

}  // namespace crust
