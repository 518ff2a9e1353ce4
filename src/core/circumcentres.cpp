// Robust circumcentres of Delaunay cells (CGAL's exact kernel for the nearly flat ones).
#include "crust/core/voronoi.hpp"

#include "crust/util/progress.hpp"

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>

#include <atomic>
#include <tbb/parallel_for.h>

namespace crust {
namespace {

// |det| / (|b||c||d|) below these: recompute in long double, then exactly.
constexpr double kLongDoubleBelow = 1e-5;
constexpr double kExactBelow = 1e-10;

template <class T>
Vec3 circumcentre_in(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const T bx = T(b.x) - T(a.x), by = T(b.y) - T(a.y), bz = T(b.z) - T(a.z);
  const T cx = T(c.x) - T(a.x), cy = T(c.y) - T(a.y), cz = T(c.z) - T(a.z);
  const T dx = T(d.x) - T(a.x), dy = T(d.y) - T(a.y), dz = T(d.z) - T(a.z);
  const T cdx = cy * dz - cz * dy, cdy = cz * dx - cx * dz, cdz = cx * dy - cy * dx;
  const T dbx = dy * bz - dz * by, dby = dz * bx - dx * bz, dbz = dx * by - dy * bx;
  const T bcx = by * cz - bz * cy, bcy = bz * cx - bx * cz, bcz = bx * cy - by * cx;
  const T det2 = T(2) * (bx * cdx + by * cdy + bz * cdz);
  const T b2 = bx * bx + by * by + bz * bz, c2 = cx * cx + cy * cy + cz * cz, d2 = dx * dx + dy * dy + dz * dz;
  return {static_cast<double>(T(a.x) + (b2 * cdx + c2 * dbx + d2 * bcx) / det2),
          static_cast<double>(T(a.y) + (b2 * cdy + c2 * dby + d2 * bcy) / det2),
          static_cast<double>(T(a.z) + (b2 * cdz + c2 * dbz + d2 * bcz) / det2)};
}

Vec3 exact_circumcentre(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  using EK = CGAL::Exact_predicates_exact_constructions_kernel;
  const auto p = [](const Vec3& v) { return EK::Point_3(v.x, v.y, v.z); };
  const EK::Point_3 cc = CGAL::circumcenter(p(a), p(b), p(c), p(d));
  return {CGAL::to_double(cc.x()), CGAL::to_double(cc.y()), CGAL::to_double(cc.z())};
}

}  // namespace

Vec3 robust_circumcentre(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, int* level) {
  const Vec3 ab = b - a, ac = c - a, ad = d - a;
  const double scale = norm(ab) * norm(ac) * norm(ad);
  const double ratio = scale > 0 ? std::abs(dot(ab, cross(ac, ad))) / scale : 0.0;
  int used = ratio >= kLongDoubleBelow ? 0 : (ratio >= kExactBelow ? 1 : 2);
  if (level) *level = used;
  if (used == 0) return circumcentre_in<double>(a, b, c, d);
  if (used == 1) return circumcentre_in<long double>(a, b, c, d);
  return exact_circumcentre(a, b, c, d);
}

std::vector<Vec3> circumcentres(const std::vector<Vec3>& points, const Tetrahedra& tets,
                                CircumcentreStats* stats, Progress* progress) {
  std::vector<Vec3> centres(tets.size());
  if (progress) progress->set_total(tets.size());
  std::atomic<std::size_t> long_double_cells{0}, exact_cells{0};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, tets.size(), 4096), [&](const auto& range) {
    std::size_t ld = 0, ex = 0;
    for (std::size_t c = range.begin(); c != range.end(); ++c) {
      const auto& v = tets.vertices[c];
      int level = 0;
      centres[c] = robust_circumcentre(points[v[0]], points[v[1]], points[v[2]], points[v[3]], &level);
      ld += level == 1;
      ex += level == 2;
    }
    if (progress) progress->advance(range.size());
    long_double_cells += ld;
    exact_cells += ex;
  });
  if (stats) {
    stats->long_double_cells = long_double_cells;
    stats->exact_cells = exact_cells;
  }
  return centres;
}

}  // namespace crust
