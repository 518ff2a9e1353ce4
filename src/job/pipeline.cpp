// The reconstruction pipeline.
#include "crust/pipeline.hpp"

#include <spdlog/spdlog.h>
#include <tbb/global_control.h>
#include <tbb/info.h>

#include "crust/crust_core.hpp"
#include "crust/disk_grid.hpp"
#include "crust/error.hpp"
#include "crust/inspect.hpp"
#include "crust/memory.hpp"
#include "crust/mesh_io.hpp"
#include "crust/point_io.hpp"
#include "crust/prepare_points.hpp"
#include "crust/repair.hpp"

namespace crust {
namespace {

Mesh assemble_mesh(const PreparedPoints& prepared, const std::vector<Triangle>& triangles) {
  Mesh mesh;
  mesh.origin = prepared.origin;
  std::vector<PointId> vertex_of(prepared.positions.size(), kNone);
  for (const Triangle& t : triangles)
    for (PointId p : t) vertex_of[p] = 0;
  for (std::size_t p = 0; p < vertex_of.size(); ++p) {
    if (vertex_of[p] == kNone) continue;
    vertex_of[p] = static_cast<PointId>(mesh.vertices.size());
    mesh.vertices.push_back(prepared.positions[p]);
    mesh.vertex_input_index.push_back(prepared.input_index[p]);
  }
  mesh.triangles.reserve(triangles.size());
  for (const Triangle& t : triangles) mesh.triangles.push_back({vertex_of[t[0]], vertex_of[t[1]], vertex_of[t[2]]});
  return mesh;
}

}  // namespace

int effective_threads(const Config& config) {
  return config.run.threads > 0 ? config.run.threads : static_cast<int>(tbb::info::default_concurrency());
}

Mesh reconstruct_points(const PointCloud& cloud, const Config& config, Report& report, const std::string& source) {
  const int threads = effective_threads(config);
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  PreparedPoints prepared;
  {
    StageTimer stage(report, "prepare");
    prepared = prepare_points(cloud, source);
    stage.count("points_in_file", static_cast<double>(cloud.points_in_file));
    stage.count("dropped_nonfinite", static_cast<double>(cloud.dropped_nonfinite));
    stage.count("duplicates_merged", static_cast<double>(prepared.duplicates.size()));
    stage.count("points", static_cast<double>(prepared.positions.size()));
    if (!prepared.duplicates.empty())
      spdlog::warn("{}: merged {} exact duplicate points", source, prepared.duplicates.size());
  }
  CrustResult crust;
  try {
    crust = crust_reconstruct(prepared.positions, config.crust, threads, report);
  } catch (const Error& e) {  // the core knows no file names: say which input is degenerate
    if (e.kind() != Error::Kind::geometry) throw;
    throw geometry_error(source + ": " + e.what());
  }
  repair_mesh(prepared.positions, crust.normals, crust.triangles, config.repair, report);
  StageTimer stage(report, "assemble");
  Mesh mesh = assemble_mesh(prepared, crust.triangles);
  stage.count("vertices", static_cast<double>(mesh.vertices.size()));
  stage.count("triangles", static_cast<double>(mesh.triangles.size()));
  stage.count("unused_points", static_cast<double>(prepared.positions.size() - mesh.vertices.size()));
  report.summary = {{"points_in_file", static_cast<double>(cloud.points_in_file)},
                    {"points", static_cast<double>(prepared.positions.size())},
                    {"vertices", static_cast<double>(mesh.vertices.size())},
                    {"triangles", static_cast<double>(mesh.triangles.size())}};
  return mesh;
}

void reconstruct_file(const std::filesystem::path& input, const std::filesystem::path& output,
                      const Config& config, Report& report, bool inspect) {
  PrivateMemorySampler sampler;
  report.input = input.string();
  report.output = output.string();
  if (!is_supported_mesh_format(output))
    throw Error(Error::Kind::usage, output.string() + ": unsupported output format (use .ply, .off or .drc)");
  const std::filesystem::path output_dir = output.parent_path();
  if (!output_dir.empty() && !std::filesystem::is_directory(output_dir))  // fail before the work, not after
    throw resource_error(output.string() + ": the output directory " + output_dir.string() + " does not exist");
  PointCloud cloud;
  {
    StageTimer stage(report, "read");
    cloud = read_points(input);
    stage.count("points", static_cast<double>(cloud.positions.size()));
  }
  const Mesh mesh = reconstruct_points(cloud, config, report, input.string());
  {
    StageTimer stage(report, "write");
    write_mesh(output, mesh, config.output);
  }
  report.peak_rss_bytes = peak_rss_bytes();
  report.peak_private_bytes = sampler.peak();
  if (inspect) {  // after the peaks: the figures describe the result, not the run
    StageTimer stage(report, "inspect");
    InspectOptions options;
    options.input_points = &cloud.positions;
    const Inspection result = inspect_mesh(mesh, options);
    report.inspection_json = inspection_json(result);
    stage.count("boundary_loops", static_cast<double>(result.topology.boundary_loops));
    stage.count("nonmanifold_edges", static_cast<double>(result.topology.nonmanifold_edges));
    stage.count("components", static_cast<double>(result.topology.components));
  }
}

void build_grid_file(const std::filesystem::path& input, const std::filesystem::path& workdir, const Config& config,
                     Report& report) {
  PrivateMemorySampler sampler;
  report.input = input.string();
  report.output = workdir.string();
  PointCloud cloud;
  {
    StageTimer stage(report, "read");
    cloud = read_points(input);
    stage.count("points", static_cast<double>(cloud.positions.size()));
  }
  {
    StageTimer stage(report, "grid");
    const DiskGrid grid = DiskGrid::build(cloud, workdir, config.grid);
    stage.count("points", static_cast<double>(grid.size()));
    stage.count("cells", static_cast<double>(grid.cell_count()));
    stage.count("cell_size", grid.cell_size());
    stage.count("points_per_cell", grid.cell_count() ? static_cast<double>(grid.size()) / grid.cell_count() : 0.0);
  }
  report.peak_rss_bytes = peak_rss_bytes();
  report.peak_private_bytes = sampler.peak();
}

}  // namespace crust
