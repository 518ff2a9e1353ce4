// Ear geometry, the angle limits and the three ear evaluations of the hole filling
// (thesis 9.3, Figs. 9.19-9.20).
//
// An ear at loop vertex v_i is the triangle (v_{i-1}, v_i, v_{i+1}) in loop order, which is
// the orientation of the mesh (the loop runs opposite to the triangles on its edges). All
// normals below are taken from the vertex order, so they are consistently oriented.
//
// Our reading of the evaluations (Fig. 9.20; smaller is better in all three):
//   angle           - the ear's inner angle at v_i (between v_{i-1} - v_i and v_{i+1} - v_i);
//   edge_length     - the length of the new edge |v_{i-1} - v_{i+1}|. The thesis sums all
//                     three edges (the perimeter), but that prefers the nearly collinear
//                     slivers of straight boundary stretches (an ear of 165 degrees across a
//                     sphere's hole had the smallest perimeter and stood at 90 degrees to the
//                     surface); the new edge alone is long for them;
//   neighbour_angle - alpha_1 * alpha_2, alpha_1 the angle between the ear's normal n_t and the
//                     normal n_1 of the triangle on edge (v_i, v_{i+1}), alpha_2 the same with
//                     the triangle on edge (v_{i-1}, v_i); the product "prefers ears with both
//                     angles small". Ties (a flat neighbourhood gives 0) are broken by the sum
//                     alpha_1 + alpha_2, then by the new edge's length.
// angle and edge_length break their ties with each other.
// The same two angles are the correctness test ("the angles between the existing triangles
// and the new ear triangle"): an ear turned by more than the fold limit from a neighbour
// folds back onto it (Fig. 9.20d).
#pragma once

#include <cmath>
#include <compare>
#include <numbers>

#include "crust/repair/repair_params.hpp"
#include "crust/util/types.hpp"

namespace crust::detail {

/// Fold limit for holes: 135 degrees. The thesis gives no value. An ear over a reflex corner
/// of a hole is turned by nearly 180 degrees against its neighbours; 135 degrees still closes
/// coarse convex corners (the slanted face of a cube corner is turned by 125 degrees).
inline constexpr double kHoleFoldLimit = 3 * std::numbers::pi / 4;
/// The "smaller angle limit" of the boundaries' shape improvement: "the triangle normal of the
/// newly added triangle must have a small difference from the normal vector of the coincident
/// triangles". Our value: 45 degrees.
inline constexpr double kBoundaryFoldLimit = std::numbers::pi / 4;
/// Shape improvement cuts only ears sharper than this: notches of the boundary such as one
/// missing triangle (the thesis adds "few triangles to create better boundary shape").
inline constexpr double kShapeMaxInnerAngle = std::numbers::pi / 2;
/// An ear whose inner angle has a sine below this is degenerate (collinear vertices).
inline constexpr double kMinEarSine = 1e-9;
/// Angles below this count as 0 in the neighbour-angle product (rounding noise on flat parts).
inline constexpr double kFlatAngle = 1e-9;

/// Angle between two vectors, accurate near 0 and pi; 0 when either is zero.
inline double accurate_angle(const Vec3& a, const Vec3& b) { return std::atan2(norm(cross(a, b)), dot(a, b)); }

/// Normal of the triangle (a, b, c) by its vertex order, length twice its area.
inline Vec3 triangle_normal(const Vec3& a, const Vec3& b, const Vec3& c) { return cross(b - a, c - a); }

struct EarGeometry {
  Vec3 normal;             // unit normal of (prev, at, next)
  double inner_angle = 0;  // at `at`
  double fold_in = 0;      // angle between `normal` and the normal of the triangle on edge (prev, at)
  double fold_out = 0;     // ... on edge (at, next)
  double new_edge = 0;     // |next - prev|
  double longest_edge = 0;
  bool degenerate = false;  // collinear or coincident vertices
};

/// The ear (prev, at, next); n_in / n_out are the normals of the triangles on (prev, at) / (at, next).
inline EarGeometry ear_geometry(const Vec3& prev, const Vec3& at, const Vec3& next, const Vec3& n_in,
                                const Vec3& n_out) {
  EarGeometry g;
  const Vec3 u = prev - at, w = next - at;
  const double lu = norm(u), lw = norm(w), lnew = norm(next - prev);
  const Vec3 n = cross(w, u);  // = (at - prev) x (next - prev): the orientation of (prev, at, next)
  g.degenerate = !(norm(n) > kMinEarSine * lu * lw);
  g.normal = normalized(n);
  g.inner_angle = accurate_angle(u, w);
  g.fold_in = accurate_angle(g.normal, n_in);
  g.fold_out = accurate_angle(g.normal, n_out);
  g.new_edge = lnew;
  g.longest_edge = std::fmax(lnew, std::fmax(lu, lw));
  return g;
}

/// Lexicographic score of an ear; the smallest is cut first.
struct EarScore {
  double primary = 0, secondary = 0, tertiary = 0;
  auto operator<=>(const EarScore&) const = default;
};

inline EarScore ear_score(const EarGeometry& g, EarEvaluation evaluation) {
  switch (evaluation) {
    case EarEvaluation::angle: return {g.inner_angle, g.new_edge, 0};
    case EarEvaluation::edge_length: return {g.new_edge, g.inner_angle, 0};
    case EarEvaluation::neighbour_angle: break;
  }
  const double a1 = g.fold_out < kFlatAngle ? 0 : g.fold_out, a2 = g.fold_in < kFlatAngle ? 0 : g.fold_in;
  return {a1 * a2, a1 + a2, g.new_edge};
}

}  // namespace crust::detail
