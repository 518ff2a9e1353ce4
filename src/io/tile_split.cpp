#include "io/tile_split.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace crust::io {

double tile_grid_step(const Mesh& mesh, int bits) {
  Bounds b;
  for (const Vec3& v : mesh.vertices) b.extend(mesh.origin + v);
  return tile_grid_step(b, bits);
}

double tile_grid_step(const Bounds& b, int bits) {
  double extent = 0;
  if (!b.empty())
    for (int i = 0; i < 3; ++i) extent = std::max(extent, b.max[i] - b.min[i]);
  if (!(extent > 0)) return 1.0;
  const int kept = std::clamp(bits, 1, kMaxTileGridBits);
  const double wanted = extent / static_cast<double>((std::int64_t{1} << kept) - 1);
  return std::ldexp(1.0, static_cast<int>(std::floor(std::log2(wanted))));
}

namespace {

Vec3 centre_of(const Mesh& mesh, FaceId f) {
  const Triangle& t = mesh.triangles[f];
  return (mesh.vertices[t[0]] + mesh.vertices[t[1]] + mesh.vertices[t[2]]) / 3.0;
}

void split(const Mesh& mesh, std::vector<FaceId>& faces, std::size_t begin, std::size_t end, std::size_t max_faces,
           std::vector<std::vector<FaceId>>& tiles) {
  if (end - begin <= max_faces) {
    tiles.emplace_back(faces.begin() + static_cast<std::ptrdiff_t>(begin), faces.begin() + static_cast<std::ptrdiff_t>(end));
    return;
  }
  Bounds b;
  for (std::size_t i = begin; i < end; ++i) b.extend(centre_of(mesh, faces[i]));
  int axis = 0;
  for (int i = 1; i < 3; ++i)
    if (b.max[i] - b.min[i] > b.max[axis] - b.min[axis]) axis = i;
  const std::size_t middle = begin + (end - begin) / 2;
  std::nth_element(faces.begin() + static_cast<std::ptrdiff_t>(begin), faces.begin() + static_cast<std::ptrdiff_t>(middle),
                   faces.begin() + static_cast<std::ptrdiff_t>(end), [&](FaceId x, FaceId y) {
                     const double cx = centre_of(mesh, x)[axis], cy = centre_of(mesh, y)[axis];
                     return cx != cy ? cx < cy : x < y;
                   });
  split(mesh, faces, begin, middle, max_faces, tiles);
  split(mesh, faces, middle, end, max_faces, tiles);
}

}  // namespace

std::vector<std::vector<FaceId>> split_into_tiles(const Mesh& mesh, std::size_t max_faces) {
  std::vector<FaceId> faces(mesh.triangles.size());
  for (std::size_t f = 0; f < faces.size(); ++f) faces[f] = static_cast<FaceId>(f);
  std::vector<std::vector<FaceId>> tiles;
  if (!faces.empty()) split(mesh, faces, 0, faces.size(), std::max<std::size_t>(max_faces, 1), tiles);
  for (auto& tile : tiles) std::sort(tile.begin(), tile.end());
  return tiles;
}

GridTile make_grid_tile(const Mesh& mesh, const std::vector<FaceId>& faces, double step) {
  std::vector<PointId> used;
  used.reserve(3 * faces.size());
  for (const FaceId f : faces) used.insert(used.end(), mesh.triangles[f].begin(), mesh.triangles[f].end());
  std::sort(used.begin(), used.end());
  used.erase(std::unique(used.begin(), used.end()), used.end());
  const auto local = [&](PointId v) {
    return static_cast<PointId>(std::lower_bound(used.begin(), used.end(), v) - used.begin());
  };
  std::vector<std::array<std::int64_t, 3>> cells;
  cells.reserve(used.size());
  std::array<std::int64_t, 3> low{}, high{};
  low.fill(std::numeric_limits<std::int64_t>::max());
  high.fill(std::numeric_limits<std::int64_t>::min());
  for (const PointId v : used) {
    const Vec3 w = mesh.origin + mesh.vertices[v];
    const std::array<std::int64_t, 3> c{std::llround(w.x / step), std::llround(w.y / step), std::llround(w.z / step)};
    for (int i = 0; i < 3; ++i) low[i] = std::min(low[i], c[i]), high[i] = std::max(high[i], c[i]);
    cells.push_back(c);
  }
  GridTile tile;
  tile.step = step;
  tile.corner = {static_cast<double>(low[0]) * step, static_cast<double>(low[1]) * step,
                 static_cast<double>(low[2]) * step};
  const auto narrow = [](std::int64_t x) { return static_cast<std::int32_t>(x); };
  for (int i = 0; i < 3; ++i) tile.high[i] = narrow(high[i] - low[i]);
  tile.grid.reserve(cells.size());
  for (const auto& c : cells) tile.grid.push_back({narrow(c[0] - low[0]), narrow(c[1] - low[1]), narrow(c[2] - low[2])});
  tile.triangles.reserve(faces.size());
  for (const FaceId f : faces) {
    const Triangle& t = mesh.triangles[f];
    tile.triangles.push_back({local(t[0]), local(t[1]), local(t[2])});
  }
  return tile;
}

}  // namespace crust::io
