// Tetrahedra prefiltering (8.7, Fig. 8.12) on hand-built tetrahedra.
#include <gtest/gtest.h>

#include <bit>

#include "crust/core/prefilter.hpp"

namespace crust {
namespace {

constexpr std::uint8_t bit(int i) { return static_cast<std::uint8_t>(1u << i); }

// A flat tetrahedron over the quadrilateral a b c d (in the plane z ~ 0, convex), with the
// diagonal a-c lifted by h: faces opposite b and d (sharing a-c) form the upper layer,
// faces opposite a and c (sharing b-d) the lower one.
std::array<Vec3, 4> flat_quad(double h) { return {Vec3{0, 0, h}, Vec3{1, -0.1, 0}, Vec3{1.1, 1, h}, Vec3{0, 1.05, 0}}; }

TEST(Prefilter, FewerThanThreeMarkedFacesAreLeftAlone) {
  const auto v = flat_quad(0.01);
  for (std::uint8_t m : {0, 1, 3, 5, 8, 12}) EXPECT_EQ(prefilter_cell(v, m), m);
}

TEST(Prefilter, FlatTetWithThreeMarkedFacesKeepsTheCoplanarPair) {
  const auto v = flat_quad(0.01);
  // Marked: opposite b, opposite d (the layer sharing a-c) and opposite a (overlapping).
  const std::uint8_t kept = prefilter_cell(v, bit(0) | bit(1) | bit(3));
  EXPECT_EQ(kept, bit(1) | bit(3));
  // Marked: both faces of the lower layer and one of the upper one.
  EXPECT_EQ(prefilter_cell(v, bit(0) | bit(2) | bit(3)), bit(0) | bit(2));
}

TEST(Prefilter, FlatTetWithFourMarkedFacesKeepsTheUpperLayer) {
  const auto v = flat_quad(0.01);
  EXPECT_EQ(prefilter_cell(v, 0xF, {0, 0, 1}), bit(1) | bit(3)) << "a-c lies above b-d";
  EXPECT_EQ(prefilter_cell(v, 0xF, {0, 0, -1}), bit(0) | bit(2)) << "seen from below, b-d is on top";
  EXPECT_EQ(std::popcount(static_cast<unsigned>(prefilter_cell(v, 0xF))), 2);
}

TEST(Prefilter, KeepsTheFanOfAValenceThreePoint) {
  // d lies just above the inside of triangle a b c: the three faces through d do not
  // overlap, and dropping one of them would leave a hole at d.
  const std::array<Vec3, 4> v{Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0.3, 0.3, 0.02}};
  const std::uint8_t fan = bit(0) | bit(1) | bit(2);  // the faces opposite a, b, c contain d
  EXPECT_EQ(prefilter_cell(v, fan), fan);
  EXPECT_EQ(prefilter_cell(v, 0xF), fan);
}

TEST(Prefilter, FatTetKeepsTheTwoFacesWithTheLargestDihedralAngle) {
  // A tetrahedron with one obtuse edge (a-b, dihedral ~ 150 degrees) between the faces
  // opposite c and d.
  const std::array<Vec3, 4> v{Vec3{-1, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0.25}, Vec3{0, -1, 0.3}};
  EXPECT_EQ(prefilter_cell(v, bit(1) | bit(2) | bit(3)), bit(2) | bit(3));
}

TEST(Prefilter, CanonicalUpIgnoresTheSignsOfTheNormals) {
  const Vec3 n{0.1, 0.2, 0.97};
  const Vec3 a = canonical_up({n, n, n, n});
  const Vec3 b = canonical_up({-n, n, -n, n});
  EXPECT_NEAR(norm(normalized(a) - normalized(b)), 0.0, 1e-12);
  EXPECT_GT(a.z, 0);
}

}  // namespace
}  // namespace crust
