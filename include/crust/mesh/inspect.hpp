// Mesh inspection: what a user got, in numbers (`crust inspect`, and the report of every
// reconstruction).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "crust/mesh/mesh_topology.hpp"
#include "crust/util/types.hpp"

namespace crust {

struct ComponentSummary {
  std::size_t triangles = 0;
  bool closed = false;
  bool orientable = true;       // consistently orientable (a Moebius strip is not)
  std::int64_t euler = 0;
  int genus = -1;               // closed orientable components only
};

struct DistanceSummary {       // relative to the reference's bounding-box diagonal
  double diagonal = 0;
  double chamfer_l1 = 0;       // mean of the two directed mean distances
  double rms = 0;              // root mean square over both directions
  double hausdorff = 0;
  double f_score_05 = 0;       // F-score at 0.5% of the diagonal
  double f_score_1 = 0;        // and at 1%
  std::size_t samples = 0;     // per surface
};

struct Inspection {
  Topology topology;
  std::vector<std::size_t> largest_loops;  // sizes (edges) of the largest boundary loops, descending (at most 10)
  std::vector<ComponentSummary> components;
  std::optional<double> used_input_fraction;  // with input points
  std::optional<DistanceSummary> distances;   // with a reference
};

struct InspectOptions {
  const std::vector<Vec3>* input_points = nullptr;  // absolute coordinates
  double input_tolerance = 0;  // a point within this of a vertex is used (a quantized file's step)
  const Mesh* reference_mesh = nullptr;             // either a mesh ...
  const std::vector<Vec3>* reference_points = nullptr;  // ... or points (absolute coordinates)
  std::size_t samples = 200000;
  unsigned seed = 0;
};

Inspection inspect_mesh(const Mesh& mesh, const InspectOptions& options = {});
std::string inspection_text(const Inspection& inspection);
std::string inspection_json(const Inspection& inspection);

}  // namespace crust
