// Small hand-built meshes with known topology, for tests of mesh code.
#pragma once

#include <cstddef>

#include "crust/util/types.hpp"

namespace crust::test {

/// Corners (0,0,0), (1,0,0), (0,1,0), (0,0,1), faces oriented outward; volume 1/6.
Mesh tetrahedron();

/// Vertices at +-1 on each axis, 8 faces oriented outward; volume 4/3.
Mesh octahedron();

/// A closed torus around the z axis: an nu x nv quad grid (u around the axis, v around the
/// tube) split into 2 * nu * nv triangles, oriented outward. Needs nu, nv >= 3.
Mesh torus_grid(std::size_t nu, std::size_t nv, double R = 2.0, double r = 0.5);

/// The unit square in the plane z = 0 as an nx x ny quad grid, 2 * nx * ny triangles
/// oriented towards +z; (nx + 1) * (ny + 1) vertices.
Mesh square_grid(std::size_t nx, std::size_t ny);

/// The ring 1 <= |p| <= 2 in the plane z = 0: nu segments around, nr across,
/// 2 * nu * nr triangles oriented towards +z. Needs nu >= 3.
Mesh annulus(std::size_t nu, std::size_t nr);

/// b's vertices moved by `offset` and appended to a, b's triangles re-indexed.
Mesh concatenate(Mesh a, const Mesh& b, const Vec3& offset = {});

/// Reverses the orientation of triangle f.
void flip_triangle(Mesh& mesh, std::size_t f);

}  // namespace crust::test
