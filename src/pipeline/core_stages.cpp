// The CRUST stages (core layer) in sequence, each a stage of the report.
#include "pipeline/core_stages.hpp"

#include <numbers>

#include "crust/core/delaunay.hpp"
#include "crust/core/manifold_extraction.hpp"
#include "crust/core/poles.hpp"
#include "crust/core/prefilter.hpp"
#include "crust/core/voronoi.hpp"
#include "crust/core/voronoi_filter.hpp"

namespace crust {

CrustResult crust_reconstruct(const std::vector<Vec3>& points, const CrustParams& params, int threads, Report& report) {
  Tetrahedra tets;
  {
    StageTimer stage(report, StageId::delaunay);
    DelaunayStats stats;
    tets = delaunay_tetrahedralize(points, params.delaunay, threads, &stats);
    stage.count("points", static_cast<double>(points.size()));
    stage.count("tetrahedra", static_cast<double>(stats.cells));
    stage.count("hull_faces", static_cast<double>(stats.hull_faces));
    stage.count("parallel", stats.parallel ? 1 : 0);
  }
  std::vector<Vec3> centres, normals;
  {
    StageTimer stage(report, StageId::circumcentres);
    CircumcentreStats stats;
    centres = circumcentres(points, tets, &stats, report.progress);
    stage.count("voronoi_vertices", static_cast<double>(centres.size()));
    stage.count("long_double_cells", static_cast<double>(stats.long_double_cells));
    stage.count("exact_cells", static_cast<double>(stats.exact_cells));
  }
  {
    StageTimer stage(report, StageId::normals);
    const PointCells incidence = incident_cells(points.size(), tets);
    normals = estimate_normals(points, tets, centres, incidence, params.normals, report.progress);
    stage.count("points", static_cast<double>(points.size()));
  }
  StageTimer stage(report, StageId::voronoi_filter);
  FaceMarks marks =
      mark_surface_faces(points, tets, centres, normals, params.theta_deg * std::numbers::pi / 180.0, report.progress);
  stage.count("marked_faces", static_cast<double>(count_marked_faces(tets, marks)));
  stage.finish();

  if (params.prefilter) {
    StageTimer pre(report, StageId::prefilter);
    const PrefilterStats ps = prefilter_tetrahedra(points, normals, tets, marks);
    pre.count("marked_before", static_cast<double>(ps.marked_before));
    pre.count("marked_after", static_cast<double>(ps.marked_after));
    pre.count("cells_filtered", static_cast<double>(ps.cells_filtered));
  }
  StageTimer extraction(report, StageId::manifold_extraction);
  const PrimarySurface surface = primary_surface(tets, marks);
  FaceMarks().swap(marks);
  std::vector<Vec3>().swap(centres);
  ExtractionStats es;
  std::vector<Triangle> triangles = extract_manifold(points, normals, surface, tets, params, &es, report.progress);
  extraction.count("candidates", static_cast<double>(surface.triangles.size()));
  extraction.count("triangles", static_cast<double>(triangles.size()));
  extraction.count("start_triangles", static_cast<double>(es.start_triangles));
  extraction.count("pinches", static_cast<double>(es.pinches));
  extraction.count("pinched_triangles_removed", static_cast<double>(es.pinched_triangles_removed));
  extraction.count("unused_points", static_cast<double>(es.unused_points));
  extraction.count("flipped_components", static_cast<double>(es.flipped_components));
  return {std::move(triangles), std::move(normals)};
}

}  // namespace crust
