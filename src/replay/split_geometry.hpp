// Internal to the replay: the plane tests of the vertex splits and the edge flips (in the
// tangent plane, on the float32 positions projected to doubles).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

#include "crust/mesh/mesh_queries.hpp"
#include "replay/corner_mesh.hpp"

namespace crust::replay::detail {

using P2 = std::array<double, 2>;

/// The exact signs, by CGAL's filtered predicates (exact_predicates.cpp): the slow path.
int orient_exact(const P2& a, const P2& b, const P2& c);
int incircle_exact(const P2& a, const P2& b, const P2& c, const P2& d);

/// The sign of the turn a -> b -> c: 1 counter-clockwise, -1 clockwise, 0 collinear. Exact:
/// the double determinant decides when it is beyond its rounding bound (Shewchuk's
/// ccwerrboundA), CGAL otherwise.
inline int orient(const P2& a, const P2& b, const P2& c) {
  const double left = (a[0] - c[0]) * (b[1] - c[1]), right = (a[1] - c[1]) * (b[0] - c[0]);
  const double det = left - right, bound = 3.3306690738754716e-16 * (std::fabs(left) + std::fabs(right));
  if (det > bound) return 1;
  if (-det > bound) return -1;
  return orient_exact(a, b, c);
}

/// 1 when d lies inside the circle through a, b, c (counter-clockwise), -1 outside, 0 on it.
/// Exact like orient (Shewchuk's iccerrboundA for the fast path).
inline int incircle(const P2& a, const P2& b, const P2& c, const P2& d) {
  const double adx = a[0] - d[0], ady = a[1] - d[1], bdx = b[0] - d[0], bdy = b[1] - d[1];
  const double cdx = c[0] - d[0], cdy = c[1] - d[1];
  const double bc = bdx * cdy - cdx * bdy, ca = cdx * ady - adx * cdy, ab = adx * bdy - bdx * ady;
  const double alift = adx * adx + ady * ady, blift = bdx * bdx + bdy * bdy, clift = cdx * cdx + cdy * cdy;
  const double det = alift * bc + blift * ca + clift * ab;
  const double permanent = (std::fabs(bdx * cdy) + std::fabs(cdx * bdy)) * alift +
                           (std::fabs(cdx * ady) + std::fabs(adx * cdy)) * blift +
                           (std::fabs(adx * bdy) + std::fabs(bdx * ady)) * clift;
  const double bound = 1.1102230246251577e-15 * permanent;
  if (det > bound) return 1;
  if (-det > bound) return -1;
  return incircle_exact(a, b, c, d);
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
  return faces_against(m.triangle_normal(t), around);
}


}  // namespace crust::replay::detail
