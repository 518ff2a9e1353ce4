// The repair stages in the thesis's order (repair layer), each a stage of the report.
#include "pipeline/repair_stages.hpp"

#include "crust/repair/boundary_filter.hpp"
#include "crust/repair/fan_filter.hpp"
#include "crust/repair/hole_filling.hpp"
#include "crust/repair/stray_components.hpp"
#include "crust/mesh/mesh_queries.hpp"


namespace crust {

namespace {

void record_holes(StageTimer& stage, const char* prefix, const HoleFillingStats& h) {
  const std::string p(prefix);
  stage.count(p + "holes", static_cast<double>(h.holes));
  stage.count(p + "filled", static_cast<double>(h.filled));
  stage.count(p + "partly_filled", static_cast<double>(h.partly_filled));
  stage.count(p + "patch_filled", static_cast<double>(h.patch_filled));
  stage.count(p + "embedding_filled", static_cast<double>(h.embedding_filled));
  stage.count(p + "left_open", static_cast<double>(h.left_open));
  stage.count(p + "gaps_filled", static_cast<double>(h.gaps_filled));
  stage.count(p + "gaps_unsupported", static_cast<double>(h.gaps_unsupported));
  stage.count(p + "polyline_filled", static_cast<double>(h.polyline_filled));
  stage.count(p + "triangles_peeled", static_cast<double>(h.triangles_peeled));
  stage.count(p + "fan_closed", static_cast<double>(h.fan_closed));
  stage.count(p + "triangles_added", static_cast<double>(h.triangles_added));
}

}  // namespace

void repair_mesh(const std::vector<Vec3>& points, const std::vector<Vec3>& normals, std::vector<Triangle>& triangles,
                 const RepairParams& params, Report& report, std::vector<PointId>* stray_vertices) {
  const auto boundary = [&](StageTimer& stage) {
    stage.count("boundary_edges", static_cast<double>(count_boundary_edges(triangles, points.size())));
  };
  if (params.fan_filter) {
    StageTimer stage(report, StageId::fan_filter);
    stage.count("boundary_edges_before", static_cast<double>(count_boundary_edges(triangles, points.size())));
    const FanFilterStats fs = fan_filter(points, normals, triangles, report.progress);
    stage.count("extra_removed", static_cast<double>(fs.extra_triangles_removed));
    stage.count("overlap_removed", static_cast<double>(fs.overlap_triangles_removed));
    stage.count("subfans_removed", static_cast<double>(fs.subfan_triangles_removed));
    // 9.1: the triangle holes left are filled at once
    record_holes(stage, "triangle_", fill_small_holes(points, normals, triangles, 3));
    boundary(stage);
  }
  if (params.boundary_filter) {
    StageTimer stage(report, StageId::boundary_filter);
    const BoundaryFilterStats bs = boundary_filter(points, normals, triangles, params, report.progress);
    stage.count("triangles_removed", static_cast<double>(bs.triangles_removed));
    stage.count("points_refiltered", static_cast<double>(bs.points_refiltered));
    boundary(stage);
  }
  if (params.fill_holes) {
    StageTimer stage(report, StageId::hole_filling);
    record_holes(stage, "", fill_holes(points, normals, triangles, params));
    boundary(stage);
  }
  if (params.stray_component_vertices > 0) {
    StageTimer stage(report, StageId::stray_components);
    const StrayComponentStats s = remove_stray_components(
        triangles, points.size(), static_cast<std::size_t>(params.stray_component_vertices), stray_vertices, &points);
    stage.count("components", static_cast<double>(s.components));
    stage.count("removed", static_cast<double>(s.removed));
    stage.count("stray_points", static_cast<double>(s.vertices));
    stage.count("triangles_removed", static_cast<double>(s.triangles));
  }
}

}  // namespace crust
