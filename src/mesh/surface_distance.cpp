// Sampled distances between two surfaces: CGAL's AABB tree for point-to-mesh distances and
// its kd-tree for point-to-points distances, queried in parallel with TBB.
//
// Every position is taken relative to one frame (the reference's centre) before it reaches
// CGAL, so large coordinate offsets do not eat the precision of the distances.
#include "mesh/surface_distance.hpp"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Orthogonal_k_neighbor_search.h>
#include <CGAL/Search_traits_3.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "crust/util/error.hpp"

namespace crust {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point3 = K::Point_3;
using Triangle3 = K::Triangle_3;
using Primitive = CGAL::AABB_triangle_primitive<K, std::vector<Triangle3>::const_iterator>;
using AabbTree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;
using NeighborSearch = CGAL::Orthogonal_k_neighbor_search<CGAL::Search_traits_3<K>>;
using KdTree = NeighborSearch::Tree;

Point3 to_point(const Vec3& p) { return {p.x, p.y, p.z}; }

/// A uniform double in [0, 1) from the top 53 bits of one raw draw.
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

double triangle_area(const Mesh& mesh, const Triangle& t) {
  const Vec3& a = mesh.vertices[t[0]];
  return 0.5 * norm(cross(mesh.vertices[t[1]] - a, mesh.vertices[t[2]] - a));
}

/// f(i) for i in [0, n), evaluated in parallel.
template <class F>
std::vector<double> parallel_map(std::size_t n, const F& f) {
  std::vector<double> out(n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) out[i] = f(i);
  });
  return out;
}

/// Exact distances to the triangles of positive area of a mesh, positions relative to `frame`.
class MeshDistance {
 public:
  MeshDistance(const Mesh& mesh, const Vec3& frame) {
    const Vec3 shift = mesh.origin - frame;
    for (const Triangle& t : mesh.triangles) {
      if (triangle_area(mesh, t) > 0)
        triangles_.emplace_back(to_point(mesh.vertices[t[0]] + shift), to_point(mesh.vertices[t[1]] + shift),
                                to_point(mesh.vertices[t[2]] + shift));
    }
    tree_.insert(triangles_.begin(), triangles_.end());
    tree_.build();
    tree_.accelerate_distance_queries();
  }
  MeshDistance(const MeshDistance&) = delete;
  MeshDistance& operator=(const MeshDistance&) = delete;

  std::vector<double> operator()(const std::vector<Vec3>& queries) const {
    return parallel_map(queries.size(),
                        [&](std::size_t i) { return std::sqrt(tree_.squared_distance(to_point(queries[i]))); });
  }

 private:
  std::vector<Triangle3> triangles_;  // the tree points into it: never moved
  AabbTree tree_;
};

/// Distances to the nearest of a set of points (relative to the same frame as the queries).
std::vector<double> distances_to_points(const std::vector<Vec3>& points, const std::vector<Vec3>& queries) {
  std::vector<Point3> cgal_points;
  cgal_points.reserve(points.size());
  for (const Vec3& p : points) cgal_points.push_back(to_point(p));
  KdTree tree(cgal_points.begin(), cgal_points.end());
  tree.build();  // before the parallel queries: the lazy build is not thread-safe
  return parallel_map(queries.size(), [&](std::size_t i) {
    const NeighborSearch search(tree, to_point(queries[i]), 1);
    return std::sqrt(search.begin()->second);
  });
}

std::vector<Vec3> relative_to(std::vector<Vec3> points, const Vec3& frame) {
  for (Vec3& p : points) p -= frame;
  return points;
}

/// At most `n` of the points, a deterministic random subset kept in file order.
std::vector<Vec3> subsample(const std::vector<Vec3>& points, std::size_t n, std::uint64_t seed) {
  if (points.size() <= n) return points;
  std::vector<std::size_t> order(points.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::mt19937_64 rng(seed);
  for (std::size_t i = 0; i < n; ++i) std::swap(order[i], order[i + rng() % (order.size() - i)]);
  order.resize(n);
  std::sort(order.begin(), order.end());
  std::vector<Vec3> out;
  out.reserve(n);
  for (const std::size_t i : order) out.push_back(points[i]);
  return out;
}

Bounds referenced_bounds(const Mesh& mesh) {
  Bounds b;
  for (const Triangle& t : mesh.triangles)
    for (const PointId v : t) b.extend(mesh.origin + mesh.vertices[v]);
  return b;
}

/// One direction of the comparison, distances already relative to the diagonal.
struct Directed {
  double sum = 0, sum_squares = 0, max = 0;
  std::size_t within_05 = 0, within_1 = 0, n = 0;
  double fraction(std::size_t k) const { return n ? static_cast<double>(k) / static_cast<double>(n) : 0.0; }
};

Directed summarize(const std::vector<double>& distances, double diagonal) {
  Directed d;
  d.n = distances.size();
  for (const double x : distances) {
    const double r = x / diagonal;
    d.sum += r;
    d.sum_squares += r * r;
    d.max = std::max(d.max, r);
    d.within_05 += r < 0.005;
    d.within_1 += r < 0.01;
  }
  return d;
}

double f_score(double precision, double recall) {
  return precision + recall > 0 ? 2 * precision * recall / (precision + recall) : 0.0;
}

DistanceSummary combine(const Directed& to_ref, const Directed& to_recon, double diagonal) {
  DistanceSummary s;
  s.diagonal = diagonal;
  s.samples = to_ref.n;
  s.chamfer_l1 = 0.5 * (to_ref.sum / static_cast<double>(to_ref.n) + to_recon.sum / static_cast<double>(to_recon.n));
  // Both directions weigh the same (as in the Chamfer distance), whatever their sample counts.
  s.rms = std::sqrt(0.5 * (to_ref.sum_squares / static_cast<double>(to_ref.n) +
                           to_recon.sum_squares / static_cast<double>(to_recon.n)));
  s.hausdorff = std::max(to_ref.max, to_recon.max);
  s.f_score_05 = f_score(to_ref.fraction(to_ref.within_05), to_recon.fraction(to_recon.within_05));
  s.f_score_1 = f_score(to_ref.fraction(to_ref.within_1), to_recon.fraction(to_recon.within_1));
  return s;
}

}  // namespace

std::vector<Vec3> sample_surface(const Mesh& mesh, std::size_t n, std::uint64_t seed) {
  std::vector<double> cdf(mesh.triangles.size());
  double total = 0;
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) cdf[f] = total += triangle_area(mesh, mesh.triangles[f]);
  if (!(total > 0)) return {};
  std::mt19937_64 rng(seed);
  std::vector<Vec3> samples;
  samples.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto at = std::upper_bound(cdf.begin(), cdf.end(), uniform01(rng) * total);
    const auto f = std::min(static_cast<std::size_t>(at - cdf.begin()), cdf.size() - 1);
    const Triangle& t = mesh.triangles[f];
    const double r1 = std::sqrt(uniform01(rng)), r2 = uniform01(rng);
    const Vec3 p = mesh.vertices[t[0]] * (1 - r1) + mesh.vertices[t[1]] * (r1 * (1 - r2)) +
                   mesh.vertices[t[2]] * (r1 * r2);
    samples.push_back(mesh.origin + p);
  }
  return samples;
}

std::vector<Vec3> subsample_points(const std::vector<Vec3>& points, std::size_t n, std::uint64_t seed) {
  return subsample(points, n, seed);
}

std::vector<double> distances_to_mesh(const Mesh& mesh, const std::vector<Vec3>& queries) {
  Bounds b;
  for (const Vec3& q : queries) b.extend(q);
  const Vec3 frame = b.empty() ? Vec3{} : b.centre();
  return MeshDistance(mesh, frame)(relative_to(queries, frame));
}

std::vector<double> distances_to_point_set(const std::vector<Vec3>& points, const std::vector<Vec3>& queries) {
  Bounds b;
  for (const Vec3& p : points) b.extend(p);
  const Vec3 frame = b.empty() ? Vec3{} : b.centre();
  return distances_to_points(relative_to(points, frame), relative_to(queries, frame));
}

DistanceSummary combine_distances(const std::vector<double>& to_ref, const std::vector<double>& to_recon, double diagonal) {
  return combine(summarize(to_ref, diagonal), summarize(to_recon, diagonal), diagonal);
}

DistanceSummary surface_distances(const Mesh& recon, const Mesh* ref_mesh, const std::vector<Vec3>* ref_points,
                                  std::size_t samples, std::uint64_t seed) {
  Bounds bounds;
  if (ref_mesh) bounds = referenced_bounds(*ref_mesh);
  else for (const Vec3& p : *ref_points) bounds.extend(p);
  const double diagonal = bounds.diagonal();
  if (!(diagonal > 0)) throw geometry_error("inspect: the reference has an empty or zero-size bounding box");
  const Vec3 frame = bounds.centre();

  const std::vector<Vec3> recon_samples = relative_to(sample_surface(recon, samples, seed), frame);
  if (recon_samples.empty()) throw geometry_error("inspect: the mesh has no triangle of positive area to sample");
  std::vector<double> to_ref, to_recon;
  const MeshDistance recon_distance(recon, frame);
  if (ref_mesh) {
    const std::vector<Vec3> ref_samples = relative_to(sample_surface(*ref_mesh, samples, seed + 1), frame);
    if (ref_samples.empty()) throw geometry_error("inspect: the reference mesh has no triangle of positive area");
    to_ref = MeshDistance(*ref_mesh, frame)(recon_samples);
    to_recon = recon_distance(ref_samples);
  } else {
    const std::vector<Vec3> all = relative_to(*ref_points, frame);
    to_ref = distances_to_points(all, recon_samples);
    to_recon = recon_distance(subsample(all, samples, seed + 1));
  }
  return combine(summarize(to_ref, diagonal), summarize(to_recon, diagonal), diagonal);
}

}  // namespace crust
