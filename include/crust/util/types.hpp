// Basic geometric types and the plain data containers every step exchanges.
#pragma once

#include <array>
#include <cmath>
#include <compare>
#include <cstdint>
#include <limits>
#include <vector>

namespace crust {

struct Vec3 {
  double x = 0, y = 0, z = 0;

  constexpr Vec3 operator+(const Vec3& o) const { return {x + o.x, y + o.y, z + o.z}; }
  constexpr Vec3 operator-(const Vec3& o) const { return {x - o.x, y - o.y, z - o.z}; }
  constexpr Vec3 operator-() const { return {-x, -y, -z}; }
  constexpr Vec3 operator*(double s) const { return {x * s, y * s, z * s}; }
  constexpr Vec3 operator/(double s) const { return {x / s, y / s, z / s}; }
  constexpr Vec3& operator+=(const Vec3& o) { x += o.x; y += o.y; z += o.z; return *this; }
  constexpr Vec3& operator-=(const Vec3& o) { x -= o.x; y -= o.y; z -= o.z; return *this; }
  constexpr bool operator==(const Vec3&) const = default;
  constexpr double operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
};

constexpr double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
constexpr double squared_norm(const Vec3& a) { return dot(a, a); }
inline Vec3 normalized(const Vec3& a) {
  const double n = norm(a);
  return n > 0 ? a / n : Vec3{};
}
inline bool is_finite(const Vec3& a) {
  return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z);
}
/// Angle in radians between two vectors (0 when either is zero).
inline double angle_between(const Vec3& a, const Vec3& b) {
  const double na = norm(a), nb = norm(b);
  if (na == 0 || nb == 0) return 0;
  const double c = dot(a, b) / (na * nb);
  return std::acos(c < -1 ? -1 : (c > 1 ? 1 : c));
}

/// Index of a point of the (prepared) point set; also the index of a mesh vertex.
using PointId = std::uint32_t;
/// Index of a Delaunay cell (finite tetrahedron).
using CellId = std::uint32_t;
/// Index of a triangle.
using FaceId = std::uint32_t;
inline constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
/// A vertex_input_index for a vertex that stands for no input point.
inline constexpr std::uint64_t kNoInputIndex = std::numeric_limits<std::uint64_t>::max();

/// An id that does not convert to or from other ids by accident: `Tag` names what it counts,
/// `value` is the number (explicit both ways). Trivially copyable, the size of T, so arrays
/// of ids can be written to disk as they are.
template <class Tag, class T>
struct StrongId {
  T value{};
  constexpr StrongId() = default;
  constexpr explicit StrongId(T v) : value(v) {}
  friend constexpr auto operator<=>(const StrongId&, const StrongId&) = default;
};

/// A merge-graph node (decimate/merge_graph.hpp): leaves are the first grid's records,
/// inner nodes the merged points, in order of creation.
using NodeId = StrongId<struct NodeTag, std::uint64_t>;

using Triangle = std::array<PointId, 3>;

/// Whether a triangle repeats a vertex (it bounds no surface; the mesh queries skip it).
inline bool is_degenerate(const Triangle& t) { return t[0] == t[1] || t[1] == t[2] || t[0] == t[2]; }

struct Bounds {
  Vec3 min{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
           std::numeric_limits<double>::infinity()};
  Vec3 max{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
           -std::numeric_limits<double>::infinity()};
  void extend(const Vec3& p) {
    min = {std::fmin(min.x, p.x), std::fmin(min.y, p.y), std::fmin(min.z, p.z)};
    max = {std::fmax(max.x, p.x), std::fmax(max.y, p.y), std::fmax(max.z, p.z)};
  }
  bool empty() const { return !(min.x <= max.x); }
  Vec3 centre() const { return (min + max) * 0.5; }
  double diagonal() const { return empty() ? 0.0 : norm(max - min); }
};

/// Points as read from a file: absolute coordinates and, for each, its index in the file.
/// Non-finite points are already dropped (and counted) by the reader.
struct PointCloud {
  std::vector<Vec3> positions;
  std::vector<std::uint64_t> input_index;  // index of the point in the input file
  std::uint64_t points_in_file = 0;        // records in the file, including dropped ones
  std::uint64_t dropped_nonfinite = 0;     // NaN/Inf records dropped by the reader
};

/// A triangle mesh. Vertex positions are relative to `origin` (recentred in double),
/// `vertex_input_index[v]` is the file index of the input point vertex v stands for.
struct Mesh {
  Vec3 origin;
  std::vector<Vec3> vertices;
  std::vector<Triangle> triangles;
  std::vector<std::uint64_t> vertex_input_index;  // empty when unknown (e.g. a mesh read from disk)
};

}  // namespace crust
