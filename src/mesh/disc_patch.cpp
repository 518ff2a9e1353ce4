#include "mesh/disc_patch.hpp"

#include <algorithm>
#include <unordered_map>
#include <unordered_set>

#include "mesh/fold_test.hpp"

namespace crust {

namespace {

/// The growing disc: its triangles, its vertices and its outer boundary as directed edges
/// a -> b (the disc on their left), by first and by second vertex.
class Disc {
 public:
  Disc(const std::vector<Triangle>& triangles, const VertexTriangles& vt) : triangles_(triangles), vt_(vt) {}

  /// The hole's cone: its boundary is the loop as traced (the mesh lies right of a -> b).
  bool start(const std::vector<PointId>& loop) {
    for (std::size_t i = 0; i < loop.size(); ++i) {
      const PointId a = loop[i], b = loop[(i + 1) % loop.size()];
      if (!vertices_.insert(a).second) return false;  // the loop passes a vertex twice
      link(a, b);
    }
    return true;
  }
  /// Adds triangle f when the disc stays a disc; false otherwise (nothing changed).
  bool add(FaceId f) {
    if (faces_.contains(f)) return false;
    const Triangle& t = triangles_[f];
    for (int k = 0; k < 3; ++k) {
      const PointId a = t[(k + 1) % 3], b = t[k], c = t[(k + 2) % 3];  // t has b -> a; c opposite
      const auto e = next_.find(a);
      if (e == next_.end() || e->second != b) continue;
      const bool after = next_.contains(b) && next_.at(b) == c;  // b -> c on the boundary too
      const bool before = prev_.contains(a) && prev_.at(a) == c;  // c -> a on the boundary too
      if (!after && !before) {
        if (vertices_.contains(c)) return false;  // would pinch the disc at c
        if (!shared(a, c, f) || !shared(c, b, f)) return false;  // the outer loop would touch a hole
        unlink(a);
        link(a, c);
        link(c, b);
        vertices_.insert(c);
      } else if (after && before) {
        return false;  // would close the disc
      } else if (after) {  // a -> b -> c becomes a -> c, b inside
        if (!star_inside(b, f) || !shared(a, c, f)) return false;
        unlink(a), unlink(b);
        link(a, c);
      } else {  // c -> a -> b becomes c -> b, a inside
        if (!star_inside(a, f) || !shared(c, b, f)) return false;
        unlink(c), unlink(a);
        link(c, b);
      }
      faces_.insert(f);
      return true;
    }
    return false;
  }
  std::vector<FaceId> faces() const {
    std::vector<FaceId> out(faces_.begin(), faces_.end());
    std::sort(out.begin(), out.end());
    return out;
  }

 private:
  void link(PointId a, PointId b) { next_[a] = b, prev_[b] = a; }
  void unlink(PointId a) {
    prev_.erase(next_.at(a));
    next_.erase(a);
  }
  /// Whether a triangle other than f has the edge (a, b): an outer edge of the disc must
  /// be shared with the rest of the mesh.
  bool shared(PointId a, PointId b, FaceId f) const {
    for (const FaceId g : vt_.of(a))
      if (g != f && detail::has_vertex(triangles_[g], b)) return true;
    return false;
  }
  /// Whether every triangle at v is in the disc once f has joined.
  bool star_inside(PointId v, FaceId f) const {
    for (const FaceId g : vt_.of(v))
      if (g != f && !faces_.contains(g)) return false;
    return true;
  }

  const std::vector<Triangle>& triangles_;
  const VertexTriangles& vt_;
  std::unordered_set<FaceId> faces_;
  std::unordered_set<PointId> vertices_;
  std::unordered_map<PointId, PointId> next_, prev_;
};

}  // namespace

std::vector<std::vector<FaceId>> disc_patches(const std::vector<Triangle>& triangles, const VertexTriangles& vt,
                                              const std::vector<PointId>& loop, int rings) {
  Disc disc(triangles, vt);
  if (loop.size() < 3 || !disc.start(loop)) return {};
  std::vector<std::vector<FaceId>> out;
  std::vector<PointId> front(loop.begin(), loop.end());
  std::unordered_set<PointId> reached(loop.begin(), loop.end());
  for (int r = 0; r < rings; ++r) {
    // The ring's candidates: triangles at the front's vertices, tried until none joins.
    std::vector<FaceId> candidates;
    for (const PointId v : front)
      for (const FaceId f : vt.of(v)) candidates.push_back(f);
    std::sort(candidates.begin(), candidates.end());
    candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
    for (bool grew = true; grew;) {
      grew = false;
      for (const FaceId f : candidates) grew = disc.add(f) || grew;
    }
    std::vector<FaceId> faces = disc.faces();
    if (!out.empty() && faces.size() == out.back().size()) break;
    out.push_back(std::move(faces));
    std::vector<PointId> next_front;
    for (const FaceId f : out.back())
      for (const PointId v : triangles[f])
        if (reached.insert(v).second) next_front.push_back(v);
    front = std::move(next_front);
  }
  return out;
}

}  // namespace crust
