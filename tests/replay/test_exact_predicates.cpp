// The replay's 2-D predicates are exact (thesis 5.1): the classroom example of Kettner et al.,
// points a few ulps off the line through (12, 12) and (24, 24), where the double determinant
// gives wrong and inconsistent signs.
#include <gtest/gtest.h>

#include <cmath>

#include "replay/split_geometry.hpp"

namespace crust::replay {
namespace {

using detail::incircle;
using detail::orient;
using detail::P2;

double naive_orient(const P2& a, const P2& b, const P2& c) {
  return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

TEST(ReplayPredicates, OrientationIsExactAFewUlpsOffALine) {
  const double u = std::ldexp(1.0, -53);
  const P2 q{12, 12}, r{24, 24};
  int naive_wrong = 0;
  for (int i = 0; i < 64; ++i)
    for (int j = 0; j < 64; ++j) {
      const P2 p{0.5 + i * u, 0.5 + j * u};
      // (q - p) x (r - p) = 12 (p_y - p_x) exactly: the sign of j - i.
      const int expected = (j > i) - (j < i);
      EXPECT_EQ(orient(p, q, r), expected) << i << ", " << j;
      const double d = naive_orient(p, q, r);
      naive_wrong += ((d > 0) - (d < 0)) != expected;
    }
  EXPECT_GT(naive_wrong, 0) << "the example must defeat the plain double determinant";
}

TEST(ReplayPredicates, InCircleSignsAndTheCocircularCase) {
  const P2 a{1, 0}, b{0, 1}, c{-1, 0};  // counter-clockwise on the unit circle
  EXPECT_EQ(incircle(a, b, c, {0, 0}), 1);
  EXPECT_EQ(incircle(a, b, c, {2, 2}), -1);
  EXPECT_EQ(incircle(a, b, c, {0, -1}), 0);
  EXPECT_EQ(incircle(c, b, a, {0, 0}), -1) << "clockwise turns the sign";
  // Far from the origin, points a few ulps inside and outside the circle through three others.
  const double big = 1 << 26;
  const P2 A{big + 3, big + 4}, B{big - 5, big}, C{big, big + 5};  // radius 5 around (big, big)
  EXPECT_EQ(incircle(A, C, B, {big + 4, big - 3}), 0) << "on the circle";
  EXPECT_EQ(incircle(A, C, B, {big + 4, std::nextafter(big - 3, big)}), 1) << "an ulp inside";
  EXPECT_EQ(incircle(A, C, B, {big + 4, std::nextafter(big - 3, 0.0)}), -1) << "an ulp outside";
}

}  // namespace
}  // namespace crust::replay
