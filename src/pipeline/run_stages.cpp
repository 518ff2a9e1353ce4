// The stages of a run that are the pipeline's own: the grid, loading, kNN, the decimation
// target, the translation back, writing and inspecting.
#include "pipeline/run_stages.hpp"

#include <algorithm>
#include <chrono>
#include <mutex>
#include <vector>

#include <spdlog/spdlog.h>

#include "crust/mesh/make_manifold.hpp"

#include "crust/decimate/grid_on_ranks.hpp"
#include "crust/dist/collectives.hpp"
#include "crust/grid/brick_iteration.hpp"
#include "crust/io/restore_positions.hpp"
#include "crust/io/tileset.hpp"
#include "crust/mesh/inspect.hpp"
#include "crust/mesh/mesh_queries.hpp"
#include "crust/pipeline/pipeline.hpp"
#include "crust/replay/replay.hpp"
#include "crust/util/memory.hpp"
#include "io/file_buffer.hpp"
#include "mesh/patch_retriangulation.hpp"

namespace crust {

/// Peak private bytes per point of the in-memory stages (Delaunay, CRUST core, repair),
/// measured on 1M and 4M points (docs/BENCHMARKS.md: 804-843 bytes per point of peak RSS),
/// with a margin.


namespace {

/// The grid of a shared job: every rank reads its share of the input and sorts the points of
/// its cells; rank 0 gathers the parts (the single process's grid: its records, their order
/// and its cells).
DiskGrid grid_on_ranks(PointStream& stream, const std::filesystem::path& workdir, const Config& config,
                       StageTimer& stage, std::optional<GridPart>* part) {
  spdlog::info("grid over {} ranks, each reading its share of the input", dist::ranks().size);
  dist::announce_work(kSharedGrid);
  GridOnRanks g = build_grid_on_ranks(stream, workdir, workdir / "grid-part", config.grid);
  stream.note_counts(g.points_in_file, g.dropped_nonfinite);
  record_rank_figures(stage, g.ranks, "grid", "points");
  if (part) *part = std::move(g.part);
  return std::move(*g.grid);
}

}  // namespace

/// The first stage: the input streamed into the disk-backed grid.
DiskGrid grid_stage(PointStream& stream, const std::filesystem::path& workdir, const Config& config,
                    Report& report, std::optional<GridPart>* part) {
  StageTimer stage(report, StageId::grid);
  DiskGrid grid = dist::shared_job() ? grid_on_ranks(stream, workdir, config, stage, part)
                                     : DiskGrid::build(stream, workdir, config.grid);
  stage.count("points_in_file", static_cast<double>(stream.points_in_file()));
  stage.count("dropped_nonfinite", static_cast<double>(stream.dropped_nonfinite()));
  stage.count("points", static_cast<double>(grid.size()));
  stage.count("input_mib", static_cast<double>(stream.file_bytes()) / (1 << 20));
  stage.count("cells", static_cast<double>(grid.cell_count()));
  stage.count("cell_size", grid.cell_size());
  stage.count("points_per_cell", grid.cell_count() ? static_cast<double>(grid.size()) / grid.cell_count() : 0.0);
  stage.count("directory_mib", static_cast<double>(grid.directory_bytes()) / (1 << 20));
  stage.count("memory_budget_mib", static_cast<double>(resolve_memory_budget(config.grid.memory_budget)) / (1 << 20));
  if (stream.dropped_nonfinite() > 0) {
    spdlog::warn("{}: dropped {} of {} points with non-finite coordinates", stream.path().string(),
                 stream.dropped_nonfinite(), stream.points_in_file());
  }
  return grid;
}

/// The grid's records as points in memory for the in-memory stages.
PointCloud load_cloud(const DiskGrid& grid, const PointStream& stream, const Config& config, Report& report) {
  StageTimer stage(report, StageId::load);
  const std::uint64_t budget = resolve_memory_budget(config.grid.memory_budget);
  const double need = kCoreBytesPerPoint * static_cast<double>(grid.size());
  if (need > static_cast<double>(budget)) {
    spdlog::warn("{}: {} points need about {} for the Delaunay and CRUST stages, more than "
                 "grid.memory_budget = {}",
                 stream.path().string(), grid.size(), format_byte_size(static_cast<std::uint64_t>(need)),
                 format_byte_size(budget));
  }
  PointCloud cloud;
  cloud.points_in_file = stream.points_in_file();
  cloud.dropped_nonfinite = stream.dropped_nonfinite();
  cloud.positions.reserve(grid.size());
  cloud.input_index.reserve(grid.size());
  for (const GridRecord& r : grid.records()) {
    cloud.positions.push_back(grid.position(r));
    cloud.input_index.push_back(r.index);
  }
  stage.count("points", static_cast<double>(cloud.positions.size()));
  return cloud;
}

/// Every point's k nearest neighbours through the grid, brick by brick (a check of the grid
/// and its benchmark).
void knn_stage(const DiskGrid& grid, std::size_t k, const Config& config, Report& report) {
  StageTimer stage(report, StageId::knn);
  const auto start = std::chrono::steady_clock::now();
  // Per query: the heap of candidates and the result (k + 1 with the point itself).
  const BrickPlan plan = plan_bricks(resolve_memory_budget(config.grid.memory_budget), (k + 1) * 24,
                                     effective_threads(config));
  std::mutex mutex;
  double total = 0;
  const std::size_t bricks = for_each_brick(grid, plan, 0, [&](const BrickView& view) {
    double sum = 0;
    for (std::size_t r = view.brick.first; r < view.brick.last; ++r) {
      const Vec3 q = grid.position(grid.record(r));
      const std::vector<std::size_t> nn = grid.knn(q, k + 1);
      if (nn.size() > 1) sum += norm(grid.position(grid.record(nn.back())) - q);
    }
    const std::lock_guard lock(mutex);
    total += sum;
  });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double n = static_cast<double>(grid.size());
  stage.count("k", static_cast<double>(k));
  stage.count("queries", n);
  stage.count("queries_per_s", seconds > 0 ? n / seconds : 0.0);
  stage.count("mean_kth_distance", n > 0 ? total / n : 0.0);
  stage.count("bricks", static_cast<double>(bricks));
  spdlog::info("kNN (k = {}) of {} points: {:.0f} queries/s over {} bricks", k, grid.size(),
               seconds > 0 ? n / seconds : 0.0, bricks);
}

/// How many points the in-memory stages may take: decimate.target_points, or what the memory
/// budget allows at the measured bytes per point.
std::uint64_t decimation_target(const Config& config, std::uint64_t held_bytes) {
  if (config.decimate.target_points > 0) return config.decimate.target_points;
  const auto budget = static_cast<double>(resolve_memory_budget(config.grid.memory_budget));
  // What stays held through the in-memory stages comes off first, but never more than half.
  const double left = std::max(budget / 2, budget - static_cast<double>(held_bytes));
  return static_cast<std::uint64_t>(left / kCoreBytesPerPoint);
}

namespace {

/// Path B of translate_back: on the original triangles, the vertices of every triangle that
/// folds and did not fold on the denoised surface go back to their denoised position, round
/// after round; at worst all do, and the denoised mesh is what was reconstructed. Returns how
/// many vertices stay denoised.
std::size_t keep_folds_denoised(Mesh& mesh, const std::vector<Vec3>& denoised, const std::vector<FaceId>& own_folds) {
  std::vector<char> own(mesh.triangles.size(), 0);
  for (const FaceId t : own_folds) own[t] = 1;
  std::size_t kept = 0;
  for (bool changed = true; changed;) {
    changed = false;
    for (const FaceId t : fold_over_triangles(mesh)) {
      if (own[t]) continue;
      for (const PointId v : mesh.triangles[t])
        if (!(mesh.vertices[v] == denoised[v])) mesh.vertices[v] = denoised[v], ++kept, changed = true;
    }
  }
  return kept;
}

}  // namespace

/// 7.2.2: every vertex back to its (raw, noisy) input point; triangles whose orientation
/// flips are counted. Fold-overs that appear are flipped away and re-triangulated as patches;
/// when that leaves more fold-overs than the reconstruction had, the vertices that fold stay
/// at their denoised positions instead (moving back never adds a fold).
void translate_back(Mesh& mesh, PointStream& stream, Report& report) {
  StageTimer stage(report, StageId::translate_back);
  const auto normals = [&] {
    std::vector<Vec3> n(mesh.triangles.size());
    for (std::size_t t = 0; t < n.size(); ++t) {
      const Triangle& tr = mesh.triangles[t];
      n[t] = cross(mesh.vertices[tr[1]] - mesh.vertices[tr[0]], mesh.vertices[tr[2]] - mesh.vertices[tr[0]]);
    }
    return n;
  };
  const std::vector<Vec3> before = normals();
  std::vector<Vec3> vertex_normals(mesh.vertices.size(), Vec3{0, 0, 0});  // of the denoised surface
  for (std::size_t t = 0; t < before.size(); ++t)
    for (const PointId v : mesh.triangles[t]) vertex_normals[v] += before[t];
  const std::vector<FaceId> own_folds = fold_over_triangles(mesh);  // the reconstruction's own
  std::vector<Vec3> denoised = mesh.vertices;  // absolute, as restore_input_positions makes the mesh
  for (Vec3& v : denoised) v += mesh.origin;
  const std::vector<Triangle> original = mesh.triangles;
  stage.count("vertices", static_cast<double>(restore_input_positions(mesh, stream)));
  const std::vector<Vec3> raw = mesh.vertices;
  const std::vector<Vec3> after = normals();
  std::size_t flipped = 0;
  for (std::size_t t = 0; t < before.size(); ++t) flipped += dot(before[t], after[t]) < 0 ? 1 : 0;
  const FoldRepair repair = repair_fold_overs(mesh, &vertex_normals);
  // What flips cannot mend (a vertex moved beyond its neighbours): the patch around is
  // re-triangulated in the plane of the denoised surface.
  const std::size_t left = repair.after > 0 ? unfold_by_patches(mesh.vertices, mesh.triangles, &vertex_normals) : 0;
  std::size_t kept_denoised = 0;
  if (fold_over_triangles(mesh).size() > own_folds.size()) {
    mesh.triangles = original;
    mesh.vertices = raw;
    kept_denoised = keep_folds_denoised(mesh, denoised, own_folds);
    spdlog::info("translate back: {} vertices stay at their denoised position (moved back they would fold the mesh)",
                 kept_denoised);
  }
  stage.count("flipped_triangles", static_cast<double>(flipped));
  stage.count("fold_overs", static_cast<double>(repair.before));
  stage.count("fold_overs_after_flips", static_cast<double>(repair.after));
  stage.count("fold_overs_left", static_cast<double>(left));
  stage.count("repair_flips", static_cast<double>(repair.flips));
  stage.count("kept_denoised", static_cast<double>(kept_denoised));
  stage.count("fold_overs_reconstructed", static_cast<double>(own_folds.size()));
  stage.count("fold_overs_final", static_cast<double>(fold_over_triangles(mesh).size()));
}

namespace {

/// Bytes Draco's encoder holds per triangle while it encodes one mesh: an upper estimate from
/// its structures (its copy of the mesh, the corner table, the quantized and predicted
/// positions, the output), about half a vertex per triangle.
constexpr double kDracoBytesPerFace = 190;

/// Why a .drc output is written as a tileset ("" when it is one file).
std::string tiles_reason(const std::filesystem::path& target, const Mesh& mesh, const Config& config) {
  if (io::lowercase_extension(target) != ".drc") return "";
  if (config.output.tiles) return "output.tiles = true";
  const std::uint64_t budget = resolve_memory_budget(config.grid.memory_budget);
  const double needed = kDracoBytesPerFace * static_cast<double>(mesh.triangles.size());
  if (needed <= static_cast<double>(budget)) return "";
  return "one .drc would need about " + format_byte_size(static_cast<std::uint64_t>(needed)) +
         " to encode, beyond grid.memory_budget " + format_byte_size(budget);
}

}  // namespace

/// Stage manifold, the last check: no non-manifold edge or vertex reaches an output.
void manifold_stage(Mesh& mesh, Report& report) {
  StageTimer stage(report, StageId::manifold);
  const ManifoldRepair r = make_manifold(mesh);
  record(stage, r);
  if (r.nonmanifold_edges + r.pinched_vertices > 0)
    spdlog::info("manifold: {} edges on three or more triangles ({} triangles removed), {} pinched vertices ({} copies "
                 "made, each at its input point)",
                 r.nonmanifold_edges, r.triangles_removed, r.pinched_vertices, r.vertices_split);
}

/// The mesh into its output's temporary, after the last check; counts: what was written
/// (after decimation and replay).
void write_stage(AtomicOutput& output, Mesh& mesh, bool keep_mesh, const Config& config, Report& report) {
  manifold_stage(mesh, report);
  StageTimer stage(report, StageId::write);
  const auto vertices = static_cast<double>(mesh.vertices.size());
  const auto triangles = static_cast<double>(mesh.triangles.size());
  if (const std::string why = tiles_reason(output.target(), mesh, config); !why.empty()) {
    const std::filesystem::path file = output.target(), dir = tileset_directory(file);
    output.become_directory(dir);
    RankTiles ranks;
    const TilesetStats tiles = write_tiles_on_ranks(config.output, ranks, [&](const TileEncoder& encoder) {
      return write_tileset(output.temp_path(), mesh, config.output, encoder);
    });
    record_tile_ranks(stage, ranks);
    spdlog::info("{}: written as a 3D Tiles 1.1 tileset of {} tiles instead ({}): {}/tileset.json, position step {}",
                 file.string(), tiles.tiles, why, dir.string(), tiles.position_step);
    stage.count("tiles", static_cast<double>(tiles.tiles));
    stage.count("bytes", static_cast<double>(tiles.bytes));
    report.output = dir.string();
    if (!keep_mesh) mesh = {};
  } else if (keep_mesh) {
    write_mesh(output, mesh, config.output);
  } else {
    write_mesh(output, std::move(mesh), config.output);  // freed early: a lower peak
  }
  count_written_mesh(stage, report, static_cast<std::uint64_t>(vertices), static_cast<std::uint64_t>(triangles));
}

/// crust inspect's figures of the result, with the exact input points.
void inspect_stage(const Mesh& mesh, PointStream& stream, Report& report) {
  StageTimer stage(report, StageId::inspect);
  // The run knows which input point each vertex stands for, also when denoising moved it off
  // its point; without that (a preview's merged points) vertices are matched by position, as
  // crust inspect --points does.
  const bool by_index = mesh.vertex_input_index.size() == mesh.vertices.size() && stream.points_in_file() > 0;
  InspectOptions options;
  PointCloud cloud;
  if (!by_index) {
    stream.scan([&](const PointBatch& batch) {
      cloud.positions.insert(cloud.positions.end(), batch.positions.begin(), batch.positions.end());
    });
    options.input_points = &cloud.positions;
  }
  Inspection result = inspect_mesh(mesh, options);
  if (by_index) {  // the fraction of the input's points that are vertices
    std::vector<std::uint64_t> used = mesh.vertex_input_index;
    std::sort(used.begin(), used.end());
    const auto distinct = static_cast<double>(std::unique(used.begin(), used.end()) - used.begin());
    result.used_input_fraction = distinct / static_cast<double>(stream.points_in_file());
  }
  report.inspection_json = inspection_json(result);
  if (result.topology.nonmanifold_edges + result.topology.nonmanifold_vertices > 0)  // a streamed output's
    spdlog::warn("the output has {} non-manifold edges and {} non-manifold vertices (the last check, stage manifold, "
                 "runs on meshes in memory; this one was streamed)",
                 result.topology.nonmanifold_edges, result.topology.nonmanifold_vertices);
  stage.count("boundary_loops", static_cast<double>(result.topology.boundary_loops));
  stage.count("nonmanifold_edges", static_cast<double>(result.topology.nonmanifold_edges));
  stage.count("nonmanifold_vertices", static_cast<double>(result.topology.nonmanifold_vertices));
  stage.count("components", static_cast<double>(result.topology.components));
}

}  // namespace crust
