// The slow path of the replay's exact 2-D predicates (split_geometry.hpp): CGAL's filtered
// orientation and in-circle tests, for the rare cases the double determinant cannot decide
// (the replay's only CGAL translation unit).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include "replay/split_geometry.hpp"

namespace crust::replay::detail {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

Kernel::Point_2 point(const P2& p) { return {p[0], p[1]}; }

}  // namespace

int orient_exact(const P2& a, const P2& b, const P2& c) {
  return static_cast<int>(CGAL::orientation(point(a), point(b), point(c)));
}

int incircle_exact(const P2& a, const P2& b, const P2& c, const P2& d) {
  return static_cast<int>(CGAL::side_of_oriented_circle(point(a), point(b), point(c), point(d)));
}

}  // namespace crust::replay::detail
