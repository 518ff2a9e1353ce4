#include "crust/io/restore_positions.hpp"

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "crust/util/error.hpp"

namespace crust {

std::size_t restore_input_positions(Mesh& mesh, PointStream& stream) {
  if (mesh.vertex_input_index.size() != mesh.vertices.size()) return 0;
  std::vector<std::pair<std::uint64_t, PointId>> wanted;  // (file index, vertex), by index
  wanted.reserve(mesh.vertices.size());
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    if (mesh.vertex_input_index[v] != kNoInputIndex) wanted.emplace_back(mesh.vertex_input_index[v], static_cast<PointId>(v));
  }
  std::sort(wanted.begin(), wanted.end());
  // Absolute coordinates with a zero origin: writers add the origin back, and (p - o) + o is
  // not always p in floating point.
  for (Vec3& v : mesh.vertices) v += mesh.origin;
  mesh.origin = {0, 0, 0};
  std::size_t next = 0;
  stream.scan([&](const PointBatch& batch) {
    // Both sequences ascend: merge the batch's indices with the wanted ones.
    std::size_t i = 0;
    while (next < wanted.size() && i < batch.input_index.size()) {
      if (batch.input_index[i] < wanted[next].first) {
        ++i;
      } else if (batch.input_index[i] > wanted[next].first) {
        break;  // not a finite record of this batch: reported below
      } else {
        mesh.vertices[wanted[next].second] = batch.positions[i];
        ++next;  // several vertices never share an input point, but allow it
        if (next < wanted.size() && wanted[next].first == batch.input_index[i]) continue;
        ++i;
      }
    }
  });
  if (next != wanted.size()) {
    throw input_error(stream.path().string(),
                      "record " + std::to_string(wanted[next].first) +
                          " is no longer a finite point: the file changed during the run");
  }
  return next;
}

}  // namespace crust
