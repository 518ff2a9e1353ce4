// 3D ear cutting of one boundary loop (thesis 9.3, Fig. 9.19). Implemented in hole_filling.cpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <numbers>
#include <queue>
#include <unordered_set>
#include <vector>

#include "crust/repair/repair_params.hpp"
#include "crust/util/types.hpp"
#include "crust/mesh/vertex_triangles.hpp"
#include "repair/boundary_loops.hpp"
#include "repair/ear_evaluation.hpp"

namespace crust::detail {

/// Why an ear may not be cut (none: it may).
enum class EarRejection {
  none,
  degenerate,       // repeated or collinear vertices
  blunt,            // inner angle not below the rules' limit (shape improvement)
  existing_edge,    // the new edge (v_{i-1}, v_{i+1}) is already in the mesh: a duplicate
                    // triangle or an edge with three triangles would follow
  overlap,          // turned by more than the fold limit against a neighbour (Fig. 9.20d)
  encloses_vertex,  // another loop vertex projects into the ear (the ear would cover it)
};

/// What the cutting may do with one loop.
struct EarRules {
  EarEvaluation evaluation = EarEvaluation::neighbour_angle;
  double fold_limit = kHoleFoldLimit;
  double max_inner_angle = std::numbers::pi;  // ears must be sharper than this
  std::size_t min_vertices = 3;                // cutting stops when the loop has this many
  bool close = true;                           // then add the last triangle (holes only)
  bool fan_close = false;                      // a few vertices left without a valid ear: close_by_fan
};

/// Holes (up to max_hole_edges edges): cut until closed.
EarRules hole_rules(EarEvaluation evaluation);
/// Boundaries: shape improvement only (sharp ears, the smaller fold limit); the loop keeps
/// more than max_hole_edges edges (so a second run classifies it the same) and at least 4.
EarRules boundary_rules(EarEvaluation evaluation, std::size_t max_hole_edges);

/// The mesh's edges: the input's through its vertex-triangle rows, the added ones in a set.
class EdgeIndex {
 public:
  EdgeIndex(const std::vector<Triangle>& triangles, const VertexTriangles& input_rows)
      : triangles_(triangles), rows_(input_rows) {}
  bool contains(PointId a, PointId b) const;
  void add_triangle(const Triangle& t);
  void remove_triangle(const Triangle& t);

 private:
  const std::vector<Triangle>& triangles_;
  const VertexTriangles& rows_;  // covers the input triangles only
  std::unordered_set<std::uint64_t> added_;
};

struct CutResult {
  std::size_t triangles_added = 0;
  bool closed = false;
};

/// Ear cutting of one loop: the best valid ear (by rules.evaluation) is cut until the rules
/// stop it or no valid ear remains; ears are re-evaluated when their loop neighbours change
/// (Fig. 9.19) or when a vertex they enclosed is cut away. Work is O(k log k) plus O(k) per
/// evaluation for the enclosure test, which looks at the kEnclosureWindow loop vertices on
/// either side of the ear (all of them in a loop of up to 2 * kEnclosureWindow + 3 vertices).
class EarCutter {
 public:
  static constexpr std::size_t kEnclosureWindow = 32;
  /// With rules.fan_close, loops of up to this many vertices left by the cutting are closed by
  /// a fan (close_by_fan): hole filling's last pass, after the patches and the peeling.
  static constexpr std::size_t kFanCloseVertices = 8;

  EarCutter(const std::vector<Vec3>& points, std::vector<Triangle>& triangles, EdgeIndex& edges,
            const TracedLoop& loop, const EarRules& rules);

  /// Why the ear at loop position `i` (of the loop as given) may not be cut now.
  EarRejection rejection(std::size_t i) const { return evaluate(static_cast<std::uint32_t>(i)).why; }
  CutResult run();

 private:
  struct Evaluation {
    EarRejection why = EarRejection::none;
    EarScore score;
    std::uint32_t blocker = kNone;  // the enclosed vertex's slot
  };
  static Evaluation rejected(EarRejection why) { return {why, EarScore{}, kNone}; }
  struct Entry {
    EarScore score;
    std::uint32_t slot, stamp;
    friend bool operator>(const Entry& a, const Entry& b) {
      return a.score != b.score ? b.score < a.score : a.slot > b.slot;
    }
  };

  Vec3 face_normal(FaceId f) const;
  Evaluation evaluate(std::uint32_t s) const;
  std::uint32_t enclosed_vertex(std::uint32_t s, const EarGeometry& g) const;
  bool encloses(const Vec3& p, std::uint32_t s, const EarGeometry& g) const;
  void refresh(std::uint32_t s);
  bool pop_best(std::uint32_t& s);
  void cut(std::uint32_t s);
  bool close_last_triangle();
  bool close_by_fan();

  const std::vector<Vec3>& points_;
  std::vector<Triangle>& triangles_;
  EdgeIndex& edges_;
  EarRules rules_;
  std::vector<PointId> vertex_;   // per slot
  std::vector<FaceId> face_out_;  // triangle on the edge (slot, next slot)
  std::vector<std::uint32_t> next_, prev_, stamp_;
  std::vector<char> alive_;
  std::vector<std::vector<std::uint32_t>> blocked_;  // ears that enclosed the slot's vertex
  std::size_t alive_count_ = 0;
  std::uint32_t some_alive_ = 0;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> heap_;
};

}  // namespace crust::detail
