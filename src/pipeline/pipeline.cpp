// The reconstruction pipeline.
#include "crust/pipeline/pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <sstream>
#include <cstdlib>
#include <optional>
#include <string_view>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>
#include <tbb/global_control.h>
#include <tbb/info.h>

#include "crust/util/atomic_file.hpp"
#include "crust/grid/brick_iteration.hpp"
#include "pipeline/core_stages.hpp"
#include "crust/decimate/decimation.hpp"
#include "pipeline/preprocess_stage.hpp"
#include "crust/mesh/mesh_queries.hpp"
#include "crust/replay/replay.hpp"
#include "crust/grid/disk_grid.hpp"
#include "crust/util/error.hpp"
#include "crust/mesh/inspect.hpp"
#include "crust/util/memory.hpp"
#include "crust/io/mesh_io.hpp"
#include "crust/io/point_stream.hpp"
#include "crust/core/prepare_points.hpp"
#include "pipeline/repair_stages.hpp"
#include "crust/io/restore_positions.hpp"
#include "crust/pipeline/work_directory.hpp"
#include "pipeline/checkpoints.hpp"
#include "pipeline/decimation_checkpoints.hpp"
#include "pipeline/resumable_step.hpp"
#include "pipeline/run_stages.hpp"
#include "crust/pipeline/html_report.hpp"
#include "crust/pipeline/path_checks.hpp"
#include "crust/pipeline/resume.hpp"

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

std::filesystem::path work_directory_for(const std::filesystem::path& output, const Config& config) {
  return config.run.workdir.empty() ? default_work_directory(output) : std::filesystem::path(config.run.workdir);
}

int effective_threads(const Config& config) {
  return config.run.threads > 0 ? config.run.threads : static_cast<int>(tbb::info::default_concurrency());
}

Mesh reconstruct_points(const PointCloud& cloud, const Config& config, Report& report, const std::string& source,
                        std::vector<std::uint64_t>* stray_points) {
  const int threads = effective_threads(config);
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  // what the in-memory stages take per point, measured (the decimation target assumes kCoreBytesPerPoint)
  const std::uint64_t private_before = current_private_bytes();
  const PrivateMemorySampler core_memory(10);
  PreparedPoints prepared;
  {
    StageTimer stage(report, StageId::prepare);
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
  std::vector<PointId> stray_vertices;
  repair_mesh(prepared.positions, crust.normals, crust.triangles, config.repair, report, &stray_vertices);
  if (stray_points)
    for (const PointId p : stray_vertices) stray_points->push_back(prepared.input_index[p]);
  StageTimer stage(report, StageId::assemble);
  Mesh mesh = assemble_mesh(prepared, crust.triangles);
  stage.count("vertices", static_cast<double>(mesh.vertices.size()));
  stage.count("triangles", static_cast<double>(mesh.triangles.size()));
  stage.count("unused_points", static_cast<double>(prepared.positions.size() - mesh.vertices.size()));
  const double core_bytes_per_point =
      static_cast<double>(std::max(core_memory.peak(), private_before) - private_before) /
      static_cast<double>(std::max<std::size_t>(prepared.positions.size(), 1));
  spdlog::info("{}: the in-memory stages took {:.0f} bytes per point above the {} held before them (the decimation "
               "target assumes {:.0f})",
               source, core_bytes_per_point, format_byte_size(private_before), kCoreBytesPerPoint);
  report.summary = {{"points_in_file", static_cast<double>(cloud.points_in_file)},
                    {"core_bytes_per_point", core_bytes_per_point},
                    {"points", static_cast<double>(prepared.positions.size())},
                    {"vertices", static_cast<double>(mesh.vertices.size())},
                    {"triangles", static_cast<double>(mesh.triangles.size())}};
  return mesh;
}

namespace {

/// What the stages of one run hand each other: the typed context of the run steps below.
struct RunContext {
  const Config& config;
  Report& report;
  PointStream& stream;
  std::filesystem::path workdir;
  std::string source;                          // the input, for messages
  AtomicOutput& mesh_output;
  bool inspect;
  PrivateMemorySampler& sampler;
  std::optional<DiskGrid> input_grid{};        // grid
  std::optional<GridPart> grid_part{};         // grid over the ranks: rank 0's part of input_grid
  std::optional<DiskGrid> preprocessed{};      // outliers, analyse, denoise: the last new grid
  bool denoised = false;                       // denoise moved points
  std::optional<DecimationResult> decimation{};  // decimate
  Mesh mesh{};                                 // load .. assemble, then replay .. write
  std::optional<StagedMesh> staged{};          // replay .. write, when the replay streams
  std::optional<StagedOnRanks> on_ranks{};     // replay .. inspect, when its parts stay on the ranks
  std::vector<std::uint64_t> stray_points{};   // of the reduced set: not joined back by the replay
  ResumeState* resume = nullptr;               // the manifests of the resumable steps
  const DiskGrid& grid() const { return preprocessed ? *preprocessed : *input_grid; }
  /// Rank 0's part of grid() while it is the grid the ranks built (nothing removed or moved).
  const GridPart* part() const { return preprocessed || !grid_part ? nullptr : &*grid_part; }
};

/// How a step's result is kept for a resumed run (resumable_step.hpp): its manifest's name,
/// the configuration keys it depends on (name prefixes, space-separated), what it saves and
/// how it loads it.
struct Resumable {
  const char* step = nullptr;  // nullptr: the step always runs (or resumes parts of itself)
  const char* depends = "";
  detail::StepResult (*save)(RunContext&) = nullptr;
  void (*load)(RunContext&, const nlohmann::json& state) = nullptr;
};

/// One step of a run: the stages of the list it covers (stages.hpp), when it applies beyond
/// the configuration (each stage also checks its own switch), what it does, and whether a
/// resumed run may take its result from the work directory.
struct RunStep {
  std::string_view stages;
  bool (*applies)(const RunContext&);
  void (*run)(RunContext&);
  Resumable resumable{};
};

/// What the grids hold in memory through the in-memory stages: their cell directories.
std::uint64_t held_by_grids(const RunContext& r) {
  return (r.input_grid ? r.input_grid->directory_bytes() : 0) + (r.preprocessed ? r.preprocessed->directory_bytes() : 0);
}

/// A grid's files, relative to the work directory.
std::vector<std::string> grid_files(const RunContext& r, const DiskGrid& grid) {
  const std::filesystem::path dir = std::filesystem::relative(grid.point_file().parent_path(), r.workdir);
  return {(dir / "points.bin").lexically_normal().string(), (dir / "cells.vdb").lexically_normal().string()};
}

/// The steps of preprocess.order (outliers, denoise), each resumable on its own: its
/// manifest is the step's name ("denoise-2" for a second denoise), its result the grid it
/// wrote, or none when it left every point as it was.
void run_preprocess_passes(RunContext& r) {
  for (const PreprocessPass& pass : preprocess_passes(r.config, r.workdir)) {
    bool moved = false;  // the pass wrote a grid
    const auto run = [&] {
      std::optional<DiskGrid> next =
          preprocess_pass(pass.step, r.grid(), pass.dir, r.config, effective_threads(r.config), r.report, r.part());
      if (!next) return;
      r.preprocessed.reset();  // the old mapping goes first
      r.preprocessed.emplace(std::move(*next));
      moved = true;
    };
    const auto save = [&] {
      detail::StepResult result;
      if (!moved) return result;
      result.state["grid"] = std::filesystem::relative(r.preprocessed->point_file().parent_path(), r.workdir).string();
      result.files = grid_files(r, *r.preprocessed);
      return result;
    };
    const auto load = [&](const nlohmann::json& state) {
      if (!state.contains("grid")) return;
      r.preprocessed.reset();
      r.preprocessed.emplace(DiskGrid::open(r.workdir / state["grid"].get<std::string>()));
    };
    detail::run_resumable({pass.name, {pass.step + "."}, run, save, load}, *r.resume, r.config, r.report);
  }
  r.denoised = r.report.stage("denoise") != nullptr;  // a denoising pass moved points
}

bool decimating(const RunContext& r) {
  return r.config.decimate.enabled && r.grid().size() > decimation_target(r.config, held_by_grids(r));
}

/// The run, in the order of the stage list.
constexpr RunStep kRunSteps[] = {
    {"grid", [](const RunContext&) { return true; },
     [](RunContext& r) {
       r.input_grid.emplace(grid_stage(r.stream, r.workdir, r.config, r.report, &r.grid_part));
       const std::filesystem::path output = r.mesh_output.target();
       check_free_space(output.parent_path(), estimated_mesh_bytes(output, r.input_grid->size()), output.string());
       // The work files still to come: the grid is there already.
       const double work = kWorkBytesPerPoint * static_cast<double>(r.input_grid->size());
       const auto have = static_cast<double>(directory_bytes(r.workdir));
       if (work > have)
         check_free_space(r.workdir, static_cast<std::uint64_t>(work - have), "the work files of " + r.source);
     },
     {"grid", "grid.", [](RunContext& r) { return detail::StepResult{grid_files(r, *r.input_grid)}; },
      [](RunContext& r, const nlohmann::json&) { r.input_grid.emplace(DiskGrid::open(r.workdir)); }}},
    {"outliers analyse denoise", [](const RunContext&) { return true; }, run_preprocess_passes},
    {"decimate", decimating,
     [](RunContext& r) {
       const std::uint64_t target = decimation_target(r.config, held_by_grids(r));
       if (r.config.decimate.target_points == 0) {
         spdlog::info("decimating to {} points: what grid.memory_budget = {} allows at {:.0f} bytes per point for the "
                      "Delaunay and CRUST stages, beside the grids' {} of cell directories",
                      target, format_byte_size(resolve_memory_budget(r.config.grid.memory_budget)), kCoreBytesPerPoint,
                      format_byte_size(held_by_grids(r)));
       }
       StageTimer stage(r.report, StageId::decimate);
       r.decimation.emplace(run_decimation(r.grid(), r.workdir, target, r.config,
                                           detail::decimation_checkpoints(*r.resume, r.workdir, r.config), stage,
                                           r.part()));
       record(stage, r.decimation->stats);
       r.decimation->reduced.points_in_file = r.stream.points_in_file();
       r.decimation->reduced.dropped_nonfinite = r.stream.dropped_nonfinite();
     },
     {"decimate", "decimate.enabled decimate.target_points decimate.max_iterations",
      [](RunContext& r) {
        detail::save_reduced_points(*r.decimation, r.workdir / detail::kReducedPointsFile);
        return detail::StepResult{{detail::kReducedPointsFile, r.decimation->merges.filename().string(),
                                   r.decimation->nodes.filename().string()},
                                  {{"leaves", r.decimation->leaves}, {"iterations", r.decimation->iterations}}};
      },
      [](RunContext& r, const nlohmann::json& state) {
        DecimationResult& d = r.decimation.emplace();
        detail::load_reduced_points(d, r.workdir / detail::kReducedPointsFile);
        d.leaves = state["leaves"].get<std::uint64_t>();
        d.iterations = state["iterations"].get<std::size_t>();
        d.merges = r.workdir / "merges.bin";
        d.nodes = r.workdir / "nodes.bin";
      }}},
    {"load prepare delaunay circumcentres normals voronoi_filter prefilter manifold_extraction fan_filter "
     "boundary_filter hole_filling stray_components assemble",
     [](const RunContext&) { return true; },
     [](RunContext& r) {
       r.mesh = r.decimation ? reconstruct_points(r.decimation->reduced, r.config, r.report, r.source, &r.stray_points)
                             : reconstruct_points(load_cloud(r.grid(), r.stream, r.config, r.report), r.config,
                                                  r.report, r.source);
     },
     {"reconstruct", "crust. repair.",
      [](RunContext& r) {
        detail::save_mesh(r.mesh, r.stray_points, r.workdir / detail::kReducedMeshFile);
        return detail::StepResult{{detail::kReducedMeshFile}};
      },
      [](RunContext& r, const nlohmann::json&) {
        detail::load_mesh(r.mesh, r.stray_points, r.workdir / detail::kReducedMeshFile);
      }}},
    {"replay", [](const RunContext& r) { return r.decimation.has_value(); },
     [](RunContext& r) {
       if (!r.config.decimate.replay) {
         r.mesh.vertex_input_index.clear();  // merged points stand for no single input point
       } else if (const std::string why = streamed_replay_reason(r.config, r.decimation->leaves,
                                                                 r.denoised && r.config.denoise.translate_back);
                  !why.empty()) {
         spdlog::info("replay: streamed region by region to the output ({})", why);
         r.staged = streamed_replay_stage(r.mesh, *r.decimation, r.grid(), r.workdir, r.stray_points, r.config, r.report,
                                          *r.resume, r.denoised ? nullptr : &r.stream,  // and the exact positions
                                          written_on_ranks(r.config, r.mesh_output.target()) ? &r.on_ranks : nullptr);
         if (r.on_ranks) r.staged.reset();  // nothing on rank 0 to keep: the replay runs again
         r.mesh = {};
       } else {
         StageTimer stage(r.report, StageId::replay);
         ReplayStats stats;
         r.mesh = replay_merges(r.mesh, *r.decimation, r.grid(), {}, &stats, &r.stray_points);
         record(stage, stats);
       }
     },
     {"replay", "decimate.replay decimate.stream_replay",
      [](RunContext& r) { return detail::save_replay_result(r.staged ? &*r.staged : nullptr); },
      [](RunContext& r, const nlohmann::json& s) { detail::load_replay_result(s, r.workdir, r.staged); r.mesh = {}; }}},
    {"", [](const RunContext&) { return true; },
     [](RunContext& r) {  // the grids and the merge graph are done with: their memory goes
       r.decimation.reset();
       r.preprocessed.reset();
       r.input_grid.reset(), r.grid_part.reset();
     }},
    {"input_positions", [](const RunContext& r) { return !r.denoised && !r.staged && !r.on_ranks; },  // streamed: in it
     [](RunContext& r) {
       StageTimer stage(r.report, StageId::input_positions);
       stage.count("vertices", static_cast<double>(restore_input_positions(r.mesh, r.stream)));
     }},
    {"translate_back", [](const RunContext& r) { return r.denoised && r.config.denoise.translate_back; },
     [](RunContext& r) { translate_back(r.mesh, r.stream, r.report); }},
    {"write", [](const RunContext&) { return true; },
     [](RunContext& r) {
       if (r.on_ranks) {
         write_on_ranks_stage(r.mesh_output, *r.on_ranks, r.config, r.report);
       } else if (r.staged) {
         write_staged_stage(r.mesh_output, *r.staged, r.workdir, r.config, r.report, *r.resume);
       } else {
         write_stage(r.mesh_output, r.mesh, r.inspect, r.config, r.report);
       }
       r.report.peak_rss_bytes = peak_rss_bytes();
       r.report.peak_private_bytes = r.sampler.peak();
     }},
    {"inspect", [](const RunContext& r) { return r.inspect; },  // after the peaks: they describe the result
     [](RunContext& r) {
       if (r.on_ranks) {
         inspect_on_ranks_stage(r.mesh_output, *r.on_ranks, r.stream, r.config, r.report);
       } else if (r.staged) {
         inspect_staged_stage(*r.staged, r.stream, r.config, r.report);
       } else {
         inspect_stage(r.mesh, r.stream, r.report);
       }
     }},
};

/// Runs a step, or takes its result from the work directory (a resumed run).
void run_step(const RunStep& step, RunContext& r) {
  const Resumable& keep = step.resumable;
  if (!keep.step) return step.run(r);
  std::vector<std::string> depends;
  std::istringstream words(keep.depends);
  for (std::string w; words >> w;) depends.push_back(w);
  detail::run_resumable({keep.step, depends, [&] { step.run(r); }, [&] { return keep.save(r); },
                         [&](const nlohmann::json& state) { keep.load(r, state); }},
                        *r.resume, r.config, r.report);
}

}  // namespace

void reconstruct_file(const std::filesystem::path& input, const std::filesystem::path& output,
                      const Config& config, Report& report, bool inspect, const std::filesystem::path& report_path,
                      const std::filesystem::path& html_path) {
  reset_peak_rss();  // this input's peak, not an earlier one's of the same process (a job)
  PrivateMemorySampler sampler(20, report.started);
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism,  // every stage, not only the core
                            static_cast<std::size_t>(effective_threads(config)));
  report.input = input.string();
  report.output = output.string();
  if (!is_supported_mesh_format(output))
    throw Error(Error::Kind::usage,
                output.string() + ": unsupported output format (supported: " + supported_mesh_formats() + ")");
  PointStream stream(input);  // input errors before anything is created
  for (const std::filesystem::path& path : {output, report_path, html_path}) create_parent_directory(path);
  check_tileset_directory(output, config);
  // Every output gets its temporary now: one that cannot be written fails before the work;
  // all of them are renamed into place together at the end, or none.
  OutputSet outputs;
  AtomicOutput& mesh_output = outputs.add(output);
  const AtomicOutput* report_output = report_path.empty() ? nullptr : &outputs.add(report_path);
  const AtomicOutput* html_output = html_path.empty() ? nullptr : &outputs.add(html_path);
  WorkDirectory work(work_directory_for(output, config), config.run.keep_workdir, config.run.resume);
  RunContext run{config, report, stream, work.path(), input.string(), mesh_output, inspect, sampler};
  ResumeState resume(work.path(), input, config.run.resume, [&stream] { return stream.content_checksum(); });
  run.resume = &resume;
  std::uint64_t workdir_peak = 0;  // after each step (files are written and removed within steps too)
  for (const RunStep& step : kRunSteps) {
    if (!step.applies(run)) continue;
    debug_pause_before(step.stages);
    run_step(step, run);
    release_free_memory();  // what the step freed, before the next one allocates
    workdir_peak = std::max(workdir_peak, directory_bytes(work.path()));
  }
  record_work_directory_peak(report, workdir_peak);
  report.memory_budget_bytes = resolve_memory_budget(config.grid.memory_budget);
  report.memory = sampler.series();
  if (report_output) report.write_json(*report_output);
  if (html_output) {  // the page embeds the mesh from its temporary: every output goes in together
    const std::string page =
        html_report_page(html_path, report.to_json(), html_path.string(), mesh_output.temp_path());
    write_bytes(html_output->temp_path(), page, html_path, "HTML report");
  }
  outputs.commit(0);  // from here an interrupt changes nothing: exit 0
  // Test hook (tests/pipeline/test_data_safety.cpp): hold the finished run to interrupt it here.
  if (const char* pause = std::getenv("CRUST_DEBUG_PAUSE_AFTER_COMMIT_MS"))
    std::this_thread::sleep_for(std::chrono::milliseconds(std::atol(pause)));
}

}  // namespace crust
