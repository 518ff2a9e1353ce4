// Fold-over repair on any mesh (e.g. after denoised points moved back to the raw scan): the
// replay's unfolding over the whole mesh.
#include "crust/replay/replay.hpp"
#include "replay/corner_mesh.hpp"
#include "replay/vertex_split.hpp"

namespace crust {

FoldRepair repair_fold_overs(Mesh& mesh, const std::vector<Vec3>* reference_normals) {
  replay::CornerMesh m = replay::build_corner_mesh(mesh);
  FoldRepair r;
  r.before = replay::count_fold_overs(m);
  if (r.before == 0) return r;
  if (reference_normals) {  // first against the reference, then against the neighbours
    replay::VertexSplitter guided(m, reference_normals);
    guided.unfold_all();
    r.flips += guided.stats().unfold_flips;
  }
  replay::VertexSplitter splitter(m);
  splitter.unfold_all();
  r.after = replay::count_fold_overs(m);
  r.flips += splitter.stats().unfold_flips;
  for (std::size_t t = 0; t < m.triangles(); ++t) mesh.triangles[t] = {m.vertex[3 * t], m.vertex[3 * t + 1], m.vertex[3 * t + 2]};
  return r;
}


}  // namespace crust
