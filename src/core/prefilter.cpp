// Tetrahedra prefiltering.
#include "crust/core/prefilter.hpp"

#include <atomic>
#include <bit>
#include <cmath>
#include <tbb/parallel_for.h>

namespace crust {
namespace {

// Inside the tetrahedron, the dihedral angle at edge (k,l) between the faces opposite i
// and opposite j is the angle between the parts of (v_j - v_k) and (v_i - v_k) orthogonal
// to the edge. The angle between the two inward face normals is pi minus it, so "smallest
// angle between normals" is "largest dihedral angle". Computed this way it stays defined
// for flat tetrahedra, where the faces' own orientation is not.
void other_two(int i, int j, int& k, int& l) {
  k = -1;
  for (int m = 0; m < 4; ++m)
    if (m != i && m != j) (k < 0 ? k : l) = m;
}

double cos_dihedral(const std::array<Vec3, 4>& v, int i, int j) {
  int k, l;
  other_two(i, j, k, l);
  const Vec3 e = normalized(v[l] - v[k]);
  Vec3 a = v[j] - v[k], b = v[i] - v[k];
  a -= e * dot(a, e);
  b -= e * dot(b, e);
  const double na = norm(a), nb = norm(b);
  return na > 0 && nb > 0 ? dot(a, b) / (na * nb) : 1.0;
}

// The three faces through vertex d (those opposite the other vertices) form a fan that
// does not overlap itself when d lies over the inside of its opposite face: then every
// dihedral angle at an edge through d is obtuse.
bool is_open_fan(const std::array<Vec3, 4>& v, int d) {
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j)
      if (i != d && j != d && cos_dihedral(v, i, j) >= 0) return false;
  return true;
}

// Height of the pair's common edge over the edge joining the two other vertices: positive
// when the pair is the upper layer of a flat tetrahedron.
double layer_height(const std::array<Vec3, 4>& v, int i, int j, const Vec3& up) {
  int k, l;
  other_two(i, j, k, l);
  return dot(up, (v[k] + v[l]) - (v[i] + v[j]));
}

}  // namespace

std::uint8_t prefilter_cell(const std::array<Vec3, 4>& v, std::uint8_t mask, const Vec3& up) {
  if (std::popcount(static_cast<unsigned>(mask)) < 3) return mask;
  for (int d = 0; d < 4; ++d) {
    const auto fan = static_cast<std::uint8_t>(0xF & ~(1u << d));
    if ((mask & fan) == fan && is_open_fan(v, d)) return fan;
  }
  // Marked pairs, best (largest dihedral angle) first.
  struct Pair { double cos; int i, j; };
  Pair best{2, -1, -1}, second{2, -1, -1};
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) {
      if (!(mask >> i & 1u) || !(mask >> j & 1u)) continue;
      const Pair p{cos_dihedral(v, i, j), i, j};
      if (p.cos < best.cos) second = best, best = p;
      else if (p.cos < second.cos) second = p;
    }
  // A flat tetrahedron has two layers (the two triangulations of its quadrilateral), both
  // nearly coplanar pairs. Taking the upper one everywhere keeps a stack of flat
  // tetrahedra consistent: the stack's inner faces are some cell's lower layer, dropped.
  const bool two_layers = second.i >= 0 && second.cos < kLayerCos && best.i != second.i && best.i != second.j &&
                          best.j != second.i && best.j != second.j;
  if (two_layers && squared_norm(up) > 0 && layer_height(v, second.i, second.j, up) > layer_height(v, best.i, best.j, up))
    best = second;
  return static_cast<std::uint8_t>((1u << best.i) | (1u << best.j));
}

Vec3 canonical_up(const std::array<Vec3, 4>& normals) {
  Vec3 up = normals[0];
  for (int k = 1; k < 4; ++k) up += dot(normals[k], normals[0]) < 0 ? -normals[k] : normals[k];
  const double ax = std::fabs(up.x), ay = std::fabs(up.y), az = std::fabs(up.z);
  const double lead = ax >= ay && ax >= az ? up.x : (ay >= az ? up.y : up.z);
  return lead < 0 ? -up : up;
}

PrefilterStats prefilter_tetrahedra(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                                    const Tetrahedra& tets, FaceMarks& marks) {
  PrefilterStats stats;
  stats.marked_before = count_marked_faces(tets, marks);
  FaceMarks drop(tets.size(), 0);
  std::atomic<std::size_t> filtered{0};
  tbb::parallel_for(tbb::blocked_range<CellId>(0, static_cast<CellId>(tets.size()), 4096), [&](const auto& r) {
    std::size_t n = 0;
    for (CellId c = r.begin(); c != r.end(); ++c) {
      if (std::popcount(static_cast<unsigned>(marks[c])) < 3) continue;
      const auto& ids = tets.vertices[c];
      const std::array<Vec3, 4> v{points[ids[0]], points[ids[1]], points[ids[2]], points[ids[3]]};
      const Vec3 up = canonical_up({normals[ids[0]], normals[ids[1]], normals[ids[2]], normals[ids[3]]});
      drop[c] = marks[c] & ~prefilter_cell(v, marks[c], up);
      ++n;
    }
    filtered += n;
  });
  tbb::parallel_for(tbb::blocked_range<CellId>(0, static_cast<CellId>(tets.size()), 4096), [&](const auto& r) {
    for (CellId c = r.begin(); c != r.end(); ++c) {
      std::uint8_t remove = drop[c];
      for (int i = 0; i < 4; ++i) {
        const CellId d = tets.neighbours[c][i];
        if (d != kNone && drop[d] && (drop[d] >> mirror_index(tets, c, d) & 1u)) remove |= std::uint8_t(1u << i);
      }
      marks[c] &= std::uint8_t(~remove);
    }
  });
  stats.cells_filtered = filtered;
  stats.marked_after = count_marked_faces(tets, marks);
  return stats;
}

}  // namespace crust
