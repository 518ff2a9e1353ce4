#include "support/meshes.hpp"

#include <cmath>
#include <numbers>
#include <utility>

namespace crust::test {
namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;

PointId id(std::size_t i) { return static_cast<PointId>(i); }

/// Two triangles a-b-c, a-c-d for the quad a-b-c-d (counter-clockwise seen from outside).
void add_quad(Mesh& mesh, std::size_t a, std::size_t b, std::size_t c, std::size_t d) {
  mesh.triangles.push_back({id(a), id(b), id(c)});
  mesh.triangles.push_back({id(a), id(c), id(d)});
}

}  // namespace

Mesh tetrahedron() {
  Mesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  mesh.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return mesh;
}

Mesh octahedron() {
  Mesh mesh;
  mesh.vertices = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (PointId x : {0u, 1u})
    for (PointId y : {2u, 3u})
      for (PointId z : {4u, 5u}) {
        // (x, y, z) is counter-clockwise seen from outside when the octant has an even
        // number of negative axes.
        const bool even = ((x == 1) + (y == 3) + (z == 5)) % 2 == 0;
        mesh.triangles.push_back(even ? Triangle{x, y, z} : Triangle{x, z, y});
      }
  return mesh;
}

Mesh torus_grid(std::size_t nu, std::size_t nv, double R, double r) {
  Mesh mesh;
  for (std::size_t i = 0; i < nu; ++i)
    for (std::size_t j = 0; j < nv; ++j) {
      const double u = kTwoPi * static_cast<double>(i) / static_cast<double>(nu);
      const double v = kTwoPi * static_cast<double>(j) / static_cast<double>(nv);
      const double ring = R + r * std::cos(v);
      mesh.vertices.push_back({ring * std::cos(u), ring * std::sin(u), r * std::sin(v)});
    }
  const auto at = [nu, nv](std::size_t i, std::size_t j) { return (i % nu) * nv + j % nv; };
  for (std::size_t i = 0; i < nu; ++i)
    for (std::size_t j = 0; j < nv; ++j)
      add_quad(mesh, at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
  return mesh;
}

Mesh square_grid(std::size_t nx, std::size_t ny) {
  Mesh mesh;
  for (std::size_t j = 0; j <= ny; ++j)
    for (std::size_t i = 0; i <= nx; ++i)
      mesh.vertices.push_back({static_cast<double>(i) / static_cast<double>(nx),
                               static_cast<double>(j) / static_cast<double>(ny), 0});
  const auto at = [nx](std::size_t i, std::size_t j) { return j * (nx + 1) + i; };
  for (std::size_t j = 0; j < ny; ++j)
    for (std::size_t i = 0; i < nx; ++i)
      add_quad(mesh, at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
  return mesh;
}

Mesh annulus(std::size_t nu, std::size_t nr) {
  Mesh mesh;
  for (std::size_t k = 0; k <= nr; ++k)
    for (std::size_t i = 0; i < nu; ++i) {
      const double radius = 1.0 + static_cast<double>(k) / static_cast<double>(nr);
      const double u = kTwoPi * static_cast<double>(i) / static_cast<double>(nu);
      mesh.vertices.push_back({radius * std::cos(u), radius * std::sin(u), 0});
    }
  const auto at = [nu](std::size_t i, std::size_t k) { return k * nu + i % nu; };
  for (std::size_t k = 0; k < nr; ++k)
    for (std::size_t i = 0; i < nu; ++i)
      add_quad(mesh, at(i, k), at(i, k + 1), at(i + 1, k + 1), at(i + 1, k));
  return mesh;
}

Mesh concatenate(Mesh a, const Mesh& b, const Vec3& offset) {
  const auto base = id(a.vertices.size());
  for (const Vec3& p : b.vertices) a.vertices.push_back(p + offset);
  for (const Triangle& t : b.triangles)
    a.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  return a;
}

void flip_triangle(Mesh& mesh, std::size_t f) {
  std::swap(mesh.triangles[f][1], mesh.triangles[f][2]);
}

}  // namespace crust::test
