// Internal: one step of the replay (thesis 12.1), the split of a merged vertex into its two
// children, and the unfolding of triangles that face against their neighbours.
//
// Splits run in parallel over disjoint vertex sets (Regions): a split confined to a region
// reads and writes only triangles whose three vertices are all in it. A triangle is checked
// as soon as it is reached (through a vertex's corner or across an edge of a checked
// triangle); reading its three vertex numbers for the check is safe because no other region
// writes a triangle with a vertex outside that region. When a split reaches outside, every
// change it made is undone from a log and it is reported back, to be retried with a bigger
// region or sequentially. The result depends on the regions only, not on the threads.
#pragma once

#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "replay/corner_mesh.hpp"

namespace crust::replay {

/// Original vertices [lo, hi) and new vertex slots [new_lo, new_hi); or, for the streamed
/// replay (`frontier` set), every vertex without an edge to a triangle that is not in memory
/// (frontier[v] == 0). A region with `walls` never fails a split for reaching outside it
/// (only when the star of the vertex itself is not in it): triangles outside are walls that
/// flips, walks and searches do not cross.
struct Region {
  std::uint32_t lo = 0, hi = 0, new_lo = 0, new_hi = 0;
  const std::vector<std::uint32_t>* frontier = nullptr;
  const std::vector<std::uint32_t>* cell_of = nullptr;  // with `frontier`: only the vertices of `cell`
  std::uint32_t cell = 0;
  const std::vector<std::uint32_t>* owner = nullptr;  // with `frontier`: only the vertices owned in [owned_lo, owned_hi)
  std::uint32_t owned_lo = 0, owned_hi = 0;
  bool walls = false;
  bool holds(std::uint32_t v) const {
    if (frontier)
      return v < frontier->size() && (*frontier)[v] == 0 && (!cell_of || (*cell_of)[v] == cell) &&
             (!owner || (*owner)[v] - owned_lo < owned_hi - owned_lo);
    return v - lo < hi - lo || v - new_lo < new_hi - new_lo;
  }
};

struct SplitStats {
  std::uint64_t splits = 0, flips = 0, sector_misses = 0, blocked_flips = 0, unfold_flips = 0, boundary_growths = 0,
                walk_blocked = 0, swapped_children = 0;
  SplitStats& operator+=(const SplitStats& o);
};

/// Triangles whose normal turns against the summed unit normals of their edge neighbours.
std::uint64_t count_fold_overs(const CornerMesh& m);
/// Those triangles, in order.
std::vector<std::uint32_t> fold_over_triangles(const CornerMesh& m);

class VertexSplitter {
 public:
  /// With `reference` (per vertex normals), "folded" means facing against those.
  explicit VertexSplitter(CornerMesh& m, const std::vector<Vec3>* reference = nullptr) : m_(m), reference_(reference) {}

  /// Vertex v (a merged node) becomes child node_a or node_b (the one that keeps its star
  /// unfolded); the other becomes the new vertex w, inserted into the triangle or onto the
  /// boundary edge it falls in, using the triangle slots t and t + 1 (preassigned holes).
  /// Positions are those of the nodes (m.nodes). Within `region` (null: no limit): returns
  /// false, with the mesh unchanged, when the split would reach outside it.
  bool split(std::uint32_t v, CompactNodeId node_a, CompactNodeId node_b, std::uint32_t w, std::uint32_t t,
             const Region* region = nullptr);
  /// Unfolds every triangle that faces against its neighbours (sequential, whole mesh; with
  /// a region of `walls`, only the triangles in it).
  void unfold_all(const Region* walls = nullptr);
  const SplitStats& stats() const { return stats_; }
  void restore_stats(const SplitStats& s) { stats_ = s; }  // a resumed replay's

 private:
  struct Plane2 {  // the tangent plane of a split: origin, axes, normal
    Vec3 o, e1, e2, n;
    std::array<double, 2> at(const Vec3& p) const { return {dot(p - o, e1), dot(p - o, e2)}; }
  };
  struct Location {
    std::uint32_t corner;
    bool boundary;                     // grow a triangle on the boundary edge facing `corner`
    std::uint32_t second = kNoCorner;  // and one on this boundary edge too (pb in the gap)
  };
  struct Quad {  // the triangles (w, x, y) and (z, y, x) of an edge
    std::uint32_t w, x, y, z;
  };
  struct Outside {};  // thrown when a confined split reaches outside its region

  void split_unconfined(std::uint32_t v, CompactNodeId node_a, CompactNodeId node_b, std::uint32_t w, std::uint32_t t);
  bool in_region(std::uint32_t t) const {
    return !region_ || (region_->holds(m_.vertex[3 * t]) && region_->holds(m_.vertex[3 * t + 1]) &&
                        region_->holds(m_.vertex[3 * t + 2]));
  }
  /// Checks that triangle t lies in the region (throws Outside otherwise).
  void require_in_region(std::uint32_t t) const {
    if (!in_region(t)) throw Outside{};
  }
  /// Whether triangle t may be crossed: in the region; outside it, false with walls, else
  /// throws Outside.
  bool enter(std::uint32_t t) const {
    if (in_region(t)) return true;
    if (region_->walls) return false;
    throw Outside{};
  }
  /// Writes a slot of the corner table, logged for undoing while confined.
  void write_undoable(std::uint32_t& slot, std::uint32_t value) {
    if (region_) undo_.emplace_back(&slot, slot);
    slot = value;
  }
  void write_undoable(CompactNodeId& slot, CompactNodeId value) { write_undoable(slot.value, value.value); }
  void link(std::uint32_t c, std::uint32_t o) {
    write_undoable(m_.opposite[c], o);
    if (o != kNoCorner) write_undoable(m_.opposite[o], c);
  }
  /// false (with walls) when a triangle of the star is outside the region.
  bool star(std::uint32_t v, std::vector<std::uint32_t>& out) const;
  Plane2 tangent_plane(std::uint32_t v);
  int inversions_if_moved(const Plane2& plane, const Vec3& p) const;
  Location locate(std::uint32_t v, const Plane2& plane, const Vec3& pb);
  std::uint32_t grow_triangle(std::uint32_t e, std::uint32_t w, std::uint32_t t);
  void split_triangle(std::uint32_t c0, std::uint32_t w, std::uint32_t t);
  void legalize(std::uint32_t w, const Plane2& plane);
  std::optional<Quad> quad(std::uint32_t c) const;
  bool try_flip(std::uint32_t c, const Plane2& plane);
  bool force_flip(std::uint32_t c, const Plane2& plane);
  void flip(std::uint32_t c);
  void unfold(std::uint32_t u, const Plane2& plane);
  int folds_near(std::uint32_t c);
  bool flip_if_fewer_folds(std::uint32_t c);
  bool has_edge(std::uint32_t a, std::uint32_t b);
  /// Folded: against the neighbours, or with reference vertex normals, against those.
  bool folded_over(std::uint32_t t, Vec3* direction = nullptr) const;

  CornerMesh& m_;
  const std::vector<Vec3>* reference_;
  const Region* region_ = nullptr;
  std::vector<std::pair<std::uint32_t*, std::uint32_t>> undo_;
  SplitStats stats_;
  std::vector<std::uint32_t> star_, edge_star_, stack_;
};

}  // namespace crust::replay
