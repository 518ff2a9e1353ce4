// Edges of a triangle soup: edge ids per triangle corner and the triangles of each edge.
#pragma once

#include <algorithm>
#include <array>
#include <tbb/parallel_sort.h>
#include <vector>

#include "crust/types.hpp"

namespace crust::detail {

struct EdgeAdjacency {
  // Edge k of triangle t joins corners k and (k+1)%3; its id is tri_edges[t][k].
  std::vector<std::array<std::uint32_t, 3>> tri_edges;
  std::vector<std::array<PointId, 2>> edge_ends;  // (smaller, larger) point id
  std::vector<std::size_t> offsets;               // triangles of edge e: tris[offsets[e]..offsets[e+1])
  std::vector<FaceId> tris;
  std::size_t edge_count() const { return edge_ends.size(); }
};

inline EdgeAdjacency build_edge_adjacency(const std::vector<Triangle>& triangles) {
  struct Rec { PointId a, b; FaceId t; std::uint32_t k; };
  std::vector<Rec> recs;
  recs.reserve(triangles.size() * 3);
  for (FaceId t = 0; t < triangles.size(); ++t)
    for (std::uint32_t k = 0; k < 3; ++k) {
      PointId a = triangles[t][k], b = triangles[t][(k + 1) % 3];
      if (a > b) std::swap(a, b);
      recs.push_back({a, b, t, k});
    }
  tbb::parallel_sort(recs.begin(), recs.end(), [](const Rec& x, const Rec& y) {
    return x.a != y.a ? x.a < y.a : (x.b != y.b ? x.b < y.b : x.t < y.t);
  });
  EdgeAdjacency adj;
  adj.tri_edges.resize(triangles.size());
  adj.tris.resize(recs.size());
  for (std::size_t i = 0; i < recs.size(); ++i) {
    if (i == 0 || recs[i].a != recs[i - 1].a || recs[i].b != recs[i - 1].b) {
      adj.edge_ends.push_back({recs[i].a, recs[i].b});
      adj.offsets.push_back(i);
    }
    const auto e = static_cast<std::uint32_t>(adj.edge_ends.size() - 1);
    adj.tri_edges[recs[i].t][recs[i].k] = e;
    adj.tris[i] = recs[i].t;
  }
  adj.offsets.push_back(recs.size());
  return adj;
}

}  // namespace crust::detail
