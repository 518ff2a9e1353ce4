// Parameters of the CRUST core (thesis chapters 4.4 and 8). Defaults are the thesis's values.
#pragma once

namespace crust {

enum class DelaunayMode { automatic, sequential, parallel };
enum class NormalMethod { pole, average };
enum class ExtractionRule { shortest_edge, smallest_angle, first_tetrahedron };

struct CrustParams {
  DelaunayMode delaunay = DelaunayMode::automatic;  // auto: parallel from 4 threads on
  NormalMethod normals = NormalMethod::average;     // 8.4 average normals, or 8.3 pole vectors
  double theta_deg = 22.5;                          // 4.4 Voronoi filtering angle
  bool prefilter = true;                            // 8.7 tetrahedra prefiltering
  ExtractionRule extraction_rule = ExtractionRule::shortest_edge;  // 8.6
  double max_normal_angle_deg = 150.0;  // 8.6 never join two triangles whose normals differ more
  bool orient_outward = true;           // flip closed components with negative volume
};

}  // namespace crust
