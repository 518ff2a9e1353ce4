// Internal to the replay: the plane tests of the vertex splits and the edge flips.
#pragma once

#include <array>
#include <cstdint>

#include "replay/corner_mesh.hpp"

namespace crust::replay::detail {

using P2 = std::array<double, 2>;

inline double orient(const P2& a, const P2& b, const P2& c) {
  return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

/// > 0 when d lies inside the circle through a, b, c (counter-clockwise).
inline double incircle(const P2& a, const P2& b, const P2& c, const P2& d) {
  const double adx = a[0] - d[0], ady = a[1] - d[1];
  const double bdx = b[0] - d[0], bdy = b[1] - d[1];
  const double cdx = c[0] - d[0], cdy = c[1] - d[1];
  const double ad = adx * adx + ady * ady, bd = bdx * bdx + bdy * bdy, cd = cdx * cdx + cdy * cdy;
  return adx * (bdy * cd - bd * cdy) - ady * (bdx * cd - bd * cdx) + ad * (bdx * cdy - bdy * cdx);
}

/// Whether triangle t faces against the sum of its edge neighbours' unit normals.
inline bool folded(const CornerMesh& m, std::uint32_t t, Vec3* around_out = nullptr) {
  Vec3 around{0, 0, 0};
  for (std::uint32_t i = 0; i < 3; ++i) {
    const std::uint32_t o = m.opposite[3 * t + i];
    if (o == kNoCorner) continue;
    const Vec3 n = m.triangle_normal(o / 3);
    if (norm(n) > 0) around += normalized(n);
  }
  if (around_out) *around_out = around;
  return norm(around) > 0 && dot(m.triangle_normal(t), around) < 0;
}


}  // namespace crust::replay::detail
