// Parameters of the mesh repair steps (thesis chapter 9). Defaults are the thesis's values.
#pragma once

namespace crust {

enum class EarEvaluation { neighbour_angle, angle, edge_length };

struct RepairParams {
  bool fan_filter = true;       // 9.1 triangle-fan filtering
  bool boundary_filter = true;  // 9.2 adaptive boundary filtering
  bool fill_holes = true;       // 9.3 hole tracing and ear-cut filling
  double boundary_c_be = 2.0;   // 9.2: m = c_be + c_se * |n_p . n_t|
  double boundary_c_se = 5.0;
  int max_hole_edges = 50;      // 9.3: larger holes are boundaries (shape improvement only)
  // Closed objects close: in a component of T triangles, holes up to this times sqrt(T) edges
  // are sampling gaps and filled too, when that is more than max_hole_edges (0 = off, the
  // default: 0.15 also fills the real holes of scans whose bottom was never seen).
  double max_hole_fraction = 0;
  // Sampling gaps: loops beyond max_hole_edges, up to this times sqrt(T) edges, are closed
  // (ear cutting, else in a plane embedding of the patch around) when every new triangle
  // stays within gap_support local edge lengths of a point (points there: a gap; none: a
  // region nobody scanned, or an open scan's rim, stays open). 0 = off. gap_support 4: a
  // round gap up to 8 edges across closes without points under it (perimeter about 25
  // edges, half the thesis's 50-edge limit); wider ones only over points.
  double max_gap_fraction = 1.0;
  double gap_support = 4.0;
  EarEvaluation ear_evaluation = EarEvaluation::neighbour_angle;  // 9.3, Fig. 9.19
  // Components with fewer vertices, beside one at least 10 times larger, are stray clusters
  // and removed (0 = keep every component).
  int stray_component_vertices = 32;
};

}  // namespace crust
