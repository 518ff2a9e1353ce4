// The stages of a run whose mesh is streamed (issue 16): the replay region by region into a
// staged mesh in the work directory, its exact positions, its output and its inspection,
// none holding the whole mesh in memory (unless it fits the budget).
#include <algorithm>
#include <optional>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "crust/dist/collectives.hpp"
#include "crust/dist/ranks.hpp"
#include "crust/io/tileset.hpp"
#include "crust/mesh/inspect.hpp"
#include "crust/replay/streamed_replay.hpp"
#include "crust/util/error.hpp"
#include "crust/util/memory.hpp"
#include "io/file_buffer.hpp"
#include "pipeline/replay_checkpoints.hpp"
#include "pipeline/resumable_step.hpp"
#include "pipeline/run_stages.hpp"

namespace crust {

namespace {

/// Where a tileset is written before it is moved beside the output (a resumed run finds it).
constexpr const char* kTilesetDirectory = "tileset";
/// Bytes Draco's encoder holds per triangle while it encodes one mesh (as write_stage).
constexpr double kDracoBytesPerFace = 190;
/// Bytes per vertex crust inspect needs for a mesh in memory (its topology, about 140 per
/// face, two faces per vertex).
constexpr double kInspectBytesPerVertex = 300;

std::uint64_t budget_of(const Config& config) { return resolve_memory_budget(config.grid.memory_budget); }

/// Whether the replay runs in parts over the ranks of a shared job.
bool replay_over_ranks(const Config& config) {
  return dist::shared_job() && dist::ranks().size > 1 && config.decimate.replay_on_ranks;
}

/// The parts of a replay in parts: the ranks, or the test hook's parts in one process; 0: none.
std::uint32_t replay_parts(const Config& config) {
  if (replay_over_ranks(config)) return static_cast<std::uint32_t>(dist::ranks().size);
  return config.run.debug_replay_parts > 1 ? static_cast<std::uint32_t>(config.run.debug_replay_parts) : 0;
}

}  // namespace

std::string streamed_replay_reason(const Config& config, std::uint64_t leaves, bool translate_back) {
  using Streaming = DecimateParams::Streaming;
  const Streaming mode = config.decimate.stream_replay;
  if (mode == Streaming::never) return "";
  if (replay_parts(config) > 0 && !translate_back) {
    return replay_over_ranks(config) ? "in parts over the " + std::to_string(dist::ranks().size) +
                                           " ranks, decimate.replay_on_ranks"
                                     : "in " + std::to_string(replay_parts(config)) + " parts, run.debug_replay_parts";
  }
  const double needed = kInMemoryReplayBytesPerPoint * static_cast<double>(leaves);
  const std::uint64_t budget = budget_of(config);
  if (mode == Streaming::automatic && needed <= static_cast<double>(budget)) return "";
  if (translate_back) {
    spdlog::warn("replay: denoise.translate_back needs the whole mesh in memory, about {} (grid.memory_budget {}): "
                 "replaying in memory",
                 format_byte_size(static_cast<std::uint64_t>(needed)), format_byte_size(budget));
    return "";
  }
  if (mode == Streaming::always) return "decimate.stream_replay = on";
  return "the whole mesh would need about " + format_byte_size(static_cast<std::uint64_t>(needed)) +
         " in memory, beyond grid.memory_budget " + format_byte_size(budget);
}

StagedMesh streamed_replay_stage(const Mesh& reduced, const DecimationResult& decimation, const DiskGrid& grid,
                                 const std::filesystem::path& workdir, const std::vector<std::uint64_t>& stray,
                                 const Config& config, Report& report, ResumeState& resume, PointStream* exact_from,
                                 std::optional<StagedOnRanks>* kept) {
  StagedMesh staged;
  std::optional<StagedOnRanks> mesh;  // the replay over the ranks: its parts on the ranks
  if (kept && !replay_over_ranks(config)) kept = nullptr;
  const StreamedReplayCheckpoints checkpoints = detail::replay_checkpoints(resume, workdir, config);
  {
    StageTimer stage(report, StageId::replay);
    StreamedReplayParams params;
    params.region_points = std::max<std::uint64_t>(10000, budget_of(config) / kStreamedRegionBytesPerPoint);
    ReplayStats stats;
    StreamedReplayStats streamed;
    const std::filesystem::path vertices = workdir / detail::kStagedVerticesFile, faces = workdir / detail::kStagedFacesFile;
    const std::uint64_t k = replay_parts(config);
    if (k > 0)  // eight regions per part: a rank's memory falls with its share of the points
      params.region_points = std::min(params.region_points, std::max<std::uint64_t>(1000, decimation.leaves / (8 * k)));
    if (k > 0 && !replay_over_ranks(config)) {
      staged = replay_streamed_in_parts(reduced, decimation, grid, vertices, faces, static_cast<std::uint32_t>(k), params,
                                        &stats, &streamed, &stray);
      stage.count("deferred_splits", static_cast<double>(streamed.deferred_splits));
    } else if (k > 0) {
      mesh = replay_parts_on_ranks(reduced, decimation, grid, workdir, stray, params, stage, stats, streamed);
      if (!exact_from && !kept) staged = gather_parts_stage(*mesh, workdir, stage);
    } else {
      staged = replay_streamed(reduced, decimation, grid, vertices, faces, params, &stats, &streamed, &stray, checkpoints);
    }
    record(stage, stats);
    stage.count("regions", static_cast<double>(streamed.regions));
    stage.count("region_points", static_cast<double>(params.region_points));
    stage.count("walled_splits", static_cast<double>(streamed.walled_splits));
    stage.count("peak_vertices_in_memory", static_cast<double>(streamed.peak_vertices_in_memory));
    spdlog::info("replay: {} regions of at most {} points, at most {} of {} vertices in memory at once",
                 streamed.regions, params.region_points, streamed.peak_vertices_in_memory,
                 mesh ? mesh->vertices : staged.vertex_count);
  }
  if (exact_from && mesh) {
    StageTimer stage(report, StageId::input_positions);
    positions_on_ranks_stage(*mesh, exact_from->path(), workdir, budget_of(config) / 4, stage);
    if (!kept) staged = gather_parts_stage(*mesh, workdir, stage);
  } else if (exact_from) {
    StageTimer stage(report, StageId::input_positions);
    const std::uint64_t window = budget_of(config) / 4;  // of the staged vertices
    stage.count("vertices", static_cast<double>(restore_staged_positions(staged, *exact_from, workdir, window)));
  }
  if (kept && mesh) *kept = std::move(mesh);
  std::error_code ec;  // the step is complete: its checkpoints are history
  for (const auto& f : checkpoints.state_files) std::filesystem::remove(f, ec);
  return staged;
}

namespace {

/// The tileset of `staged` into `workdir`/tileset as the resumable step "tiles": a checkpoint
/// after each batch of tiles (the test hook run.debug_stop_after = "tiles-batch-N"), its
/// files the step's result; a resumed run keeps what a killed one wrote.
TilesetStats tiles_step(const StagedMesh& staged, const std::filesystem::path& workdir, const Config& config,
                        Report& report, ResumeState& resume, RankTiles& ranks) {
  const std::filesystem::path dir = workdir / kTilesetDirectory;
  TilesetStats tiles;
  const auto run = [&] {
    TilesetCheckpoints c;
    const std::optional<nlohmann::json> partial = resume.partial();
    if (partial) c.resume_from = &partial->at("done");
    std::size_t batches = 0;
    c.batch_done = [&](const nlohmann::json& done, const std::vector<WrittenFile>& files) {
      std::vector<KnownFile> known;
      for (const WrittenFile& f : files) known.push_back({std::string(kTilesetDirectory) + "/" + f.name, f.size, f.checksum});
      resume.checkpoint({}, {{"done", done}}, {}, known);
      detail::debug_stop(config, "tiles-batch-" + std::to_string(++batches));
    };
    tiles = write_tiles_on_ranks(config.output, ranks, [&](const TileEncoder& encoder) {
      return write_staged_tileset(dir, staged, config.output, budget_of(config) / 4, c, encoder);
    });
  };
  const auto save = [&] {
    detail::StepResult result;
    for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
      if (e.is_regular_file()) result.files.push_back(std::filesystem::relative(e.path(), workdir).string());
    std::sort(result.files.begin(), result.files.end());
    result.state = {{"tiles", tiles.tiles}, {"bytes", tiles.bytes}, {"position_step", tiles.position_step},
                    {"moved_vertices", tiles.moved_vertices}};
    return result;
  };
  const auto load = [&](const nlohmann::json& state) {
    tiles.tiles = state.at("tiles").get<std::size_t>();
    tiles.bytes = state.at("bytes").get<std::uint64_t>();
    tiles.position_step = state.at("position_step").get<double>();
    tiles.moved_vertices = state.at("moved_vertices").get<std::uint64_t>();
  };
  detail::run_resumable({"tiles", {"output."}, run, save, load}, resume, config, report);
  return tiles;
}

/// `from` renamed to the empty directory `to`; copied when they are on different file systems.
void move_directory(const std::filesystem::path& from, const std::filesystem::path& to) {
  std::error_code ec;
  std::filesystem::rename(from, to, ec);
  if (!ec) return;
  std::filesystem::copy(from, to, std::filesystem::copy_options::recursive, ec);
  if (ec) throw resource_error(to.string() + ": cannot move the tileset here (" + ec.message() + ")");
  std::filesystem::remove_all(from, ec);
}

}  // namespace

void write_staged_stage(AtomicOutput& output, const StagedMesh& staged, const std::filesystem::path& workdir,
                        const Config& config, Report& report, ResumeState& resume) {
  StageTimer stage(report, StageId::write);
  const std::filesystem::path file = output.target();
  const std::string ext = io::lowercase_extension(file);
  const double faces = static_cast<double>(staged.face_count);
  const std::uint64_t budget = budget_of(config);
  if (ext == ".ply") {
    write_staged_ply(output.temp_path(), staged, config.output);
  } else if (ext == ".drc" && (config.output.tiles || kDracoBytesPerFace * faces > static_cast<double>(budget))) {
    const std::filesystem::path dir = tileset_directory(file);
    output.become_directory(dir);
    RankTiles ranks;
    const TilesetStats tiles = tiles_step(staged, workdir, config, report, resume, ranks);
    record_tile_ranks(stage, ranks);
    move_directory(workdir / kTilesetDirectory, output.temp_path());
    spdlog::info("{}: written as a 3D Tiles 1.1 tileset of {} tiles ({}): {}/tileset.json, position step {}",
                 file.string(), tiles.tiles,
                 config.output.tiles ? "output.tiles = true"
                                     : "one .drc would need about " +
                                           format_byte_size(static_cast<std::uint64_t>(kDracoBytesPerFace * faces)) +
                                           " to encode, beyond grid.memory_budget " + format_byte_size(budget),
                 dir.string(), tiles.position_step);
    stage.count("tiles", static_cast<double>(tiles.tiles));
    stage.count("bytes", static_cast<double>(tiles.bytes));
    report.output = dir.string();
  } else {
    if (ext != ".drc")
      spdlog::warn("{}: {} output is assembled in memory; .ply and tiled .drc stream", file.string(), ext);
    write_mesh(output, read_staged_mesh(staged), config.output);
  }
  count_written_mesh(stage, report, staged.vertex_count, staged.face_count);
}

void count_written_mesh(StageTimer& stage, Report& report, std::uint64_t vertices, std::uint64_t faces) {
  stage.count("vertices", static_cast<double>(vertices));
  stage.count("triangles", static_cast<double>(faces));
  // Set here, not only by the in-memory stages: a resumed run may have taken those from its work directory.
  const auto set = [&](const std::string& key, double v) {
    for (auto& [k, value] : report.summary)
      if (k == key) return void(value = v);
    report.summary.emplace_back(key, v);
  };
  set("points_in_file", report.count("grid", "points_in_file", 0));
  set("points", report.count("prepare", "points", 0));
  set("vertices", static_cast<double>(vertices));
  set("triangles", static_cast<double>(faces));
  account_points(report);
}

bool written_on_ranks(const Config& config, const std::filesystem::path& output) {
  return config.output.write_on_ranks && io::lowercase_extension(output) == ".ply";
}

bool inspection_fits(std::uint64_t vertices, const Config& config) {
  const double needed = kInspectBytesPerVertex * static_cast<double>(vertices);
  if (needed <= static_cast<double>(budget_of(config))) return true;
  spdlog::info("inspect: skipped, the mesh of {} vertices would need about {} in memory (grid.memory_budget {})",
               vertices, format_byte_size(static_cast<std::uint64_t>(needed)), format_byte_size(budget_of(config)));
  return false;
}

void inspect_staged_stage(const StagedMesh& staged, PointStream& stream, const Config& config, Report& report) {
  if (inspection_fits(staged.vertex_count, config)) inspect_stage(read_staged_mesh(staged), stream, report);
}

}  // namespace crust
