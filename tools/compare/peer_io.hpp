// The frame every peer runner shares: the points are read with crust's own readers (the same
// files, the same formats, non-finite points dropped), recentred on their bounding box's
// centre as crust does, and the result is written as PLY with crust's writer. Usage of every
// runner: NAME IN OUT.ply; one line of JSON on stdout: points, vertices, triangles, seconds
// of the reconstruction alone.
#pragma once

#include <chrono>
#include <cstdio>
#include <exception>
#include <functional>
#include <string>
#include <vector>

#include "crust/io/mesh_io.hpp"
#include "crust/io/point_io.hpp"
#include "crust/util/types.hpp"

namespace crust::compare {

/// Reads argv[1], calls `reconstruct` on the recentred points (it returns a mesh in the same
/// frame), writes argv[2]. Returns the process's exit code.
inline int run_peer(int argc, char** argv, const char* name,
                    const std::function<Mesh(std::vector<Vec3>&&)>& reconstruct) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s IN OUT.ply\n", name);
    return 2;
  }
  try {
    const PointCloud cloud = read_points(argv[1]);
    Bounds b;
    for (const Vec3& p : cloud.positions) b.extend(p);
    const Vec3 origin = b.empty() ? Vec3{} : b.centre();
    std::vector<Vec3> points;
    points.reserve(cloud.positions.size());
    for (const Vec3& p : cloud.positions) points.push_back(p - origin);
    const auto start = std::chrono::steady_clock::now();
    Mesh mesh = reconstruct(std::move(points));
    mesh.origin = origin;
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("{\"method\": \"%s\", \"points\": %zu, \"vertices\": %zu, \"triangles\": %zu, \"seconds\": %.3f}\n", name,
                cloud.positions.size(), mesh.vertices.size(), mesh.triangles.size(), seconds);
    write_mesh(argv[2], mesh);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", name, e.what());
    return 1;
  }
}

/// An interpolating peer's result: the input points and the triangles found over them.
template <class Facets>
Mesh interpolating_mesh(std::vector<Vec3>&& points, const Facets& facets) {
  Mesh mesh;
  mesh.vertices = std::move(points);
  for (const auto& f : facets) {
    mesh.triangles.push_back({static_cast<PointId>(f[0]), static_cast<PointId>(f[1]), static_cast<PointId>(f[2])});
  }
  return mesh;
}

}  // namespace crust::compare
