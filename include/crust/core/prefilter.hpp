// Tetrahedra prefiltering (thesis 8.7, Fig. 8.12): a tetrahedron with three or four marked
// faces keeps only the two whose normals, oriented towards the tetrahedron, make the
// smallest angle (the two that lie flattest against each other); the others are unmarked.
// One exception, so that no sample point is lost: when the marked faces include the three
// faces through one vertex and that vertex lies over the inside of the opposite face, the
// three form a fan that does not overlap (a point of valence three), and the fan is kept.
// Flat tetrahedra come in stacks (nearly cocircular samples); each keeps its upper layer
// so that the stack's choices agree (see prefilter_cell).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "crust/core/voronoi_filter.hpp"

namespace crust {

/// Cosine below which both layers of a flat tetrahedron count as nearly coplanar pairs.
inline constexpr double kLayerCos = -0.866;  // dihedral angle above 150 degrees

/// The faces to keep of one tetrahedron with vertices v and marked-face mask `mask`
/// (bit i = face opposite vertex i). Masks with fewer than 3 bits are returned unchanged.
/// A flat tetrahedron has two nearly coplanar pairs (its two layers); of these the upper
/// one along `up` is kept (with `up` zero, the flatter one).
std::uint8_t prefilter_cell(const std::array<Vec3, 4>& v, std::uint8_t mask, const Vec3& up = {});

/// A direction shared by neighbouring cells on one surface sheet: the vertex normals,
/// aligned with the first and summed, signed so that its largest coordinate is positive.
Vec3 canonical_up(const std::array<Vec3, 4>& normals);

struct PrefilterStats {
  std::size_t marked_before = 0;   // distinct marked faces before
  std::size_t marked_after = 0;    // and after prefiltering
  std::size_t cells_filtered = 0;  // tetrahedra that had 3 or 4 marked faces
};

/// Applies prefilter_cell to every cell, in parallel. A face is unmarked when either of its
/// two cells drops it, so the result does not depend on the order of the cells.
PrefilterStats prefilter_tetrahedra(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                                    const Tetrahedra& tets, FaceMarks& marks);

}  // namespace crust
