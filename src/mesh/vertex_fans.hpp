// Internal: the fans of triangles around a vertex (pinched_vertices.cpp, make_manifold.cpp).
#pragma once

#include <algorithm>
#include <array>
#include <span>
#include <vector>

#include "crust/util/types.hpp"

namespace crust::mesh {

/// The two corners of triangle t other than v.
inline std::array<PointId, 2> others(const Triangle& t, PointId v) {
  return t[0] == v ? std::array{t[1], t[2]} : (t[1] == v ? std::array{t[2], t[0]} : std::array{t[0], t[1]});
}

/// Labels the fans of v among `around` (triangles of v): triangles sharing an edge through v
/// (a second common corner) are one fan. `label[i]` is around[i]'s fan (an index into
/// around), `size[f]` the triangles of fan f. Returns the largest fan.
inline int label_fans(const std::vector<Triangle>& tris, std::span<const FaceId> around, PointId v,
                      std::vector<int>& label, std::vector<int>& size) {
  label.resize(around.size());
  for (std::size_t i = 0; i < around.size(); ++i) label[i] = static_cast<int>(i);
  const auto find = [&](int x) {
    while (label[x] != x) x = label[x] = label[label[x]];
    return x;
  };
  for (std::size_t i = 0; i < around.size(); ++i) {
    const auto a = others(tris[around[i]], v);
    for (std::size_t j = i + 1; j < around.size(); ++j) {
      const auto b = others(tris[around[j]], v);
      if (a[0] == b[0] || a[0] == b[1] || a[1] == b[0] || a[1] == b[1])
        label[find(static_cast<int>(i))] = find(static_cast<int>(j));
    }
  }
  size.assign(around.size(), 0);
  for (std::size_t i = 0; i < around.size(); ++i) ++size[label[i] = find(static_cast<int>(i))];
  return static_cast<int>(std::max_element(size.begin(), size.end()) - size.begin());
}

}  // namespace crust::mesh
