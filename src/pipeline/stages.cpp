// The stage list of a run (see stages.hpp).
#include "crust/pipeline/stages.hpp"

#include <algorithm>
#include <array>
#include <sstream>

#include "crust/pipeline/report.hpp"

namespace crust {
namespace {

bool always(const Config&) { return true; }
bool in_order(const Config& c, const char* step) {
  return std::find(c.preprocess.order.begin(), c.preprocess.order.end(), step) != c.preprocess.order.end();
}

constexpr std::array<StageInfo, 25> kStages{{
    {StageId::grid, "grid", StageGroup::front, "the input read into the disk-backed 3D grid (7.1)", always},
    {StageId::knn, "knn", StageGroup::front, "k nearest neighbours of every point (crust grid --knn only)",
     [](const Config&) { return false; }},
    {StageId::outliers, "outliers", StageGroup::front, "outlier removal (outliers.method)",
     [](const Config& c) { return c.outliers.method != OutlierMethod::none && in_order(c, "outliers"); }},
    {StageId::analyse, "analyse", StageGroup::front, "the automatic denoising measures the noise on a sample",
     [](const Config& c) { return c.denoise.method == DenoiseMethod::automatic && in_order(c, "denoise"); }},
    {StageId::denoise, "denoise", StageGroup::front,
     "denoising (denoise.method; the automatic one only when the analysis finds noise)",
     [](const Config& c) { return c.denoise.method != DenoiseMethod::none && in_order(c, "denoise"); }},
    {StageId::decimate, "decimate", StageGroup::front,
     "merging mutually nearest pairs, recording the merge graph (7.3; when there are more points than the target)",
     [](const Config& c) { return c.decimate.enabled; }},
    {StageId::load, "load", StageGroup::front, "the grid's points into memory (when not decimating)", always},
    {StageId::prepare, "prepare", StageGroup::core, "recentred, duplicates merged, Morton order", always},
    {StageId::delaunay, "delaunay", StageGroup::core, "Delaunay tetrahedronization (CGAL)", always},
    {StageId::circumcentres, "circumcentres", StageGroup::core, "Voronoi vertices, exact where needed", always},
    {StageId::normals, "normals", StageGroup::core, "point normals from the poles (8.3, 8.4)", always},
    {StageId::voronoi_filter, "voronoi_filter", StageGroup::core, "Voronoi filtering with angle theta (8.5)",
     always},
    {StageId::prefilter, "prefilter", StageGroup::core, "tetrahedra prefiltering (8.5.1)",
     [](const Config& c) { return c.crust.prefilter; }},
    {StageId::manifold_extraction, "manifold_extraction", StageGroup::core, "manifold extraction (8.6)", always},
    {StageId::fan_filter, "fan_filter", StageGroup::repair, "triangle-fan filtering (9.1)",
     [](const Config& c) { return c.repair.fan_filter; }},
    {StageId::boundary_filter, "boundary_filter", StageGroup::repair, "adaptive boundary filtering (9.2)",
     [](const Config& c) { return c.repair.boundary_filter; }},
    {StageId::hole_filling, "hole_filling", StageGroup::repair, "hole tracing and filling (9.3), sampling gaps",
     [](const Config& c) { return c.repair.fill_holes; }},
    {StageId::stray_components, "stray_components", StageGroup::repair, "small stray components removed",
     [](const Config& c) { return c.repair.stray_component_vertices > 0; }},
    {StageId::assemble, "assemble", StageGroup::repair, "the mesh of the used points", always},
    {StageId::replay, "replay", StageGroup::back, "the merge graph replayed backwards (12.1; after decimating)",
     [](const Config& c) { return c.decimate.enabled && c.decimate.replay; }},
    {StageId::input_positions, "input_positions", StageGroup::back,
     "the vertices put back at their input positions, bit for bit (when no point was denoised)", always},
    {StageId::translate_back, "translate_back", StageGroup::back,
     "denoised vertices moved back to their raw positions where no fold follows (7.2)",
     [](const Config& c) { return c.denoise.translate_back; }},
    {StageId::manifold, "manifold", StageGroup::back,
     "the last check: triangles beyond two on an edge removed, a pinched vertex split (in memory)", always},
    {StageId::write, "write", StageGroup::back, "the output mesh written (PLY, OFF, OBJ, Draco)", always},
    {StageId::inspect, "inspect", StageGroup::back, "topology and distances of the result (with a report)", always},
}};

}  // namespace

std::span<const StageInfo> stages() { return kStages; }

const StageInfo& stage_info(StageId id) { return kStages[static_cast<std::size_t>(id)]; }

std::string_view group_name(StageGroup group) {
  switch (group) {
    case StageGroup::front: return "front";
    case StageGroup::core: return "core";
    case StageGroup::repair: return "repair";
    case StageGroup::back: return "back";
  }
  return "?";
}

std::string stages_as_text(const Config& config) {
  std::ostringstream out;
  for (const StageInfo& s : kStages) {
    out << s.name << std::string(s.name.size() < 20 ? 20 - s.name.size() : 1, ' ') << group_name(s.group)
        << std::string(8 - group_name(s.group).size(), ' ') << (s.enabled(config) ? "on " : "off") << "  "
        << s.description << "\n";
  }
  return out.str();
}

std::string stages_as_json(const Config& config) {
  std::ostringstream out;
  out << "[";
  for (std::size_t i = 0; i < kStages.size(); ++i) {
    const StageInfo& s = kStages[i];
    out << (i ? ",\n " : "\n ") << "{\"name\": " << json_quote(s.name) << ", \"group\": " << json_quote(group_name(s.group))
        << ", \"enabled\": " << (s.enabled(config) ? "true" : "false")
        << ", \"description\": " << json_quote(s.description) << "}";
  }
  out << "\n]\n";
  return out.str();
}

}  // namespace crust
