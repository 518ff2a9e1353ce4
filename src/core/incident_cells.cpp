// Point -> incident cells, as compressed rows (counting sort over the cells' vertices).
#include "crust/core/voronoi.hpp"

namespace crust {

PointCells incident_cells(std::size_t point_count, const Tetrahedra& tets) {
  PointCells pc;
  pc.offsets.assign(point_count + 1, 0);
  for (const auto& v : tets.vertices)
    for (PointId p : v) ++pc.offsets[p + 1];
  for (std::size_t p = 0; p < point_count; ++p) pc.offsets[p + 1] += pc.offsets[p];
  pc.cells.resize(pc.offsets[point_count]);
  std::vector<std::size_t> fill(pc.offsets.begin(), pc.offsets.end() - 1);
  for (CellId c = 0; c < tets.size(); ++c)
    for (PointId p : tets.vertices[c]) pc.cells[fill[p]++] = c;
  return pc;
}

}  // namespace crust
