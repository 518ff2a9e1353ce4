// Internal to the pipeline: the stages of a run that are the pipeline's own (see stages.hpp
// for the list; pipeline.cpp runs them).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "crust/decimate/decimation.hpp"
#include "crust/grid/disk_grid.hpp"
#include "crust/io/mesh_io.hpp"
#include "crust/io/point_stream.hpp"
#include "crust/io/staged_mesh.hpp"
#include "crust/io/tileset.hpp"
#include "crust/pipeline/config.hpp"
#include "crust/preprocess/preprocess.hpp"
#include "crust/replay/streamed_replay.hpp"
#include "crust/pipeline/report.hpp"
#include "crust/pipeline/resume.hpp"
#include "crust/util/atomic_file.hpp"
#include "crust/util/types.hpp"

namespace crust {

/// Peak private bytes per point of the in-memory stages (prepare to assemble), as every run
/// measures and logs them (summary key core_bytes_per_point; docs/BENCHMARKS.md, "Bytes per
/// point of the in-memory stages"): 730-888 on sampled, merged-scan, room and decimated inputs
/// of 0.3-1M points; this is the largest with a margin of 12%.
inline constexpr double kCoreBytesPerPoint = 1000;
/// The work directory's peak per input point, for the free-space check at the start:
/// measured after each step at 48 (noisy dragon, 200k), 72 (bunny merged scans) and 119 bytes
/// (the same decimated to 100k: the merge graph and the levels' grids), with a margin.
inline constexpr double kWorkBytesPerPoint = 160;

/// Peak private bytes per output vertex of the in-memory replay and the write after it
/// (docs/BENCHMARKS.md, decimation and replay: 196 at 10M points, 206 at 30M): beyond the
/// budget at this rate, the replay streams.
inline constexpr double kInMemoryReplayBytesPerPoint = 200;
/// The budget's share per point of a streamed replay's region: its vertices in memory with
/// their frontier, the compaction's copy and what the run holds besides.
inline constexpr std::uint64_t kStreamedRegionBytesPerPoint = 512;

/// Stage grid: the input streamed into the disk-backed grid in `workdir`.
/// `part` (a shared job): rank 0's part of the grid built over the ranks, for the decimation.
DiskGrid grid_stage(PointStream& stream, const std::filesystem::path& workdir, const Config& config, Report& report,
                    std::optional<GridPart>* part = nullptr);

/// Stage load: the grid's records as points in memory for the in-memory stages.
PointCloud load_cloud(const DiskGrid& grid, const PointStream& stream, const Config& config, Report& report);

/// Stage knn: every point's k nearest neighbours through the grid, brick by brick.
void knn_stage(const DiskGrid& grid, std::size_t k, const Config& config, Report& report);

/// How many points the in-memory stages may take: decimate.target_points, or what the memory
/// budget allows at kCoreBytesPerPoint after `held_bytes` that stay held through them (the
/// grids' cell directories: 359 MiB at 100M points; deterministic, unlike a measurement).
std::uint64_t decimation_target(const Config& config, std::uint64_t held_bytes = 0);

/// Stage decimate: decimate(), or decimate_on_ranks() when one input is spread over the
/// ranks of an MPI job (dist::shared_job; rank 0 calls the other ranks in, whose figures go
/// into `stage`; `part`: rank 0's part of `grid` when the ranks built it and keep theirs).
/// shared_decimation.cpp.
DecimationResult run_decimation(const DiskGrid& grid, const std::filesystem::path& workdir, std::uint64_t target,
                                const Config& config, const DecimationCheckpoints& checkpoints, StageTimer& stage,
                                const GridPart* part = nullptr);

/// The steps rank 0 of a shared job calls the other ranks into (dist::announce_work).
inline constexpr const char* kSharedGrid = "grid";
inline constexpr const char* kSharedOutliers = "outliers";
inline constexpr const char* kSharedDecimation = "decimate";
inline constexpr const char* kSharedTiles = "tiles";
inline constexpr const char* kSharedDenoise = "denoise";
inline constexpr const char* kSharedReplay = "replay";
inline constexpr const char* kSharedPositions = "positions";
inline constexpr const char* kSharedPly = "ply";
inline constexpr const char* kSharedGather = "gather";

/// Every rank's figures of a step over the ranks into `stage` (ranks, rankN_<points>,
/// rankN_seconds, rankN_peak_private_bytes, rankN_bytes_sent) and the log.
void record_rank_figures(StageTimer& stage, const std::vector<RankFigures>& ranks, const std::string& step,
                         const std::string& points);

/// A denoising iteration over the ranks of a shared job (shared_preprocess.cpp): rank 0
/// passes its grid `from` (the others nullptr) and gets the next grid in `dir`, the single
/// process's; every rank's part goes to `rank_dir` meanwhile. `moved` and `figures` (rank 0)
/// add up the points moved, the ranks' seconds and the points rank 0 moved itself (their
/// neighbours beyond the halo). `part`: this rank's part of `from` when the ranks built it (rank
/// 0's choice counts: with one, every rank sends its part's records instead of rank 0 its
/// grid). Collective.
struct RankPass {
  std::vector<double> seconds;                   // per rank, over the passes
  std::vector<std::uint64_t> peak_private_bytes;  // per rank, the highest over the passes
  std::vector<std::uint64_t> bytes_sent;          // per rank, over the passes
  std::uint64_t unproven = 0;
};
std::optional<DiskGrid> pass_on_ranks(const DiskGrid* from, const std::filesystem::path& dir,
                                      const std::filesystem::path& rank_dir, const GridParams& grid_params,
                                      const GridPass& pass, std::uint64_t* moved, RankPass* figures,
                                      const GridPart* part = nullptr);

/// The candidates of a round of local outliers (CandidateFinder, preprocess.hpp) over the
/// ranks of a shared job, each bounding the cells of its part of the input grid
/// (shared_outliers.cpp): on rank 0 every candidate in record order and every rank's figures;
/// rank 0's `k` and `floor` count. Collective.
std::vector<std::size_t> outlier_candidates_on_ranks(const GridPart& part, std::size_t k, double floor,
                                                     std::vector<RankFigures>* figures);

/// A staged tileset's tiles encoded over the ranks of a shared job (shared_tiles.cpp): rank
/// 0's encoder (tiles_on_ranks) sends each rank its share of every batch, encodes its own
/// and writes every tile; end_tiles_on_ranks() ends the step; the others serve it in
/// serve_tiles. Collective: while the step runs, every rank is in it.
struct RankTiles {
  std::vector<std::uint64_t> tiles;               // per rank
  std::vector<double> seconds;                    // encoding (rank 0: its own tiles), per rank
  std::vector<std::uint64_t> peak_private_bytes;  // per rank, over the step so far
  std::vector<std::uint64_t> bytes_sent;          // per rank, over the step so far
};
TileEncoder tiles_on_ranks(const OutputParams& params, RankTiles& figures);
void end_tiles_on_ranks();
void serve_tiles(const OutputParams& params);
/// `write(encoder)`: in a shared job (rank 0) with the tiles encoded on every rank (the
/// others called in and, after, sent back to wait), else with this process's encoder.
TilesetStats write_tiles_on_ranks(const OutputParams& params, RankTiles& figures,
                                  const std::function<TilesetStats(const TileEncoder&)>& write);
/// The tiles each rank encoded, into the write stage (a shared job's; none otherwise).
void record_tile_ranks(StageTimer& stage, const RankTiles& ranks);

/// Stage translate_back (7.2.2): every vertex back to its raw input point where no fold follows.
void translate_back(Mesh& mesh, PointStream& stream, Report& report);

/// Stage write: the mesh into its output's temporary (moved out unless `keep_mesh`).
void write_stage(AtomicOutput& output, Mesh& mesh, bool keep_mesh, const Config& config, Report& report);

/// Every input point accounted for, into the report's summary: `not_vertex_nonfinite`,
/// `_outlier`, `_duplicate` (exact duplicates merged), `_stray` (in stray components),
/// `_not_placed` (left out by the reconstruction or not placed by the replay), `_decimated`
/// (a preview without replay) and `_unaccounted` (the rest: 0), from the counts of the
/// stages that ran; logged.
void account_points(Report& report);

/// The work directory's peak size (`bytes`, measured after each run step) into the summary
/// (`workdir_peak_bytes`, `workdir_bytes_per_point` of the points in the file); logged.
void record_work_directory_peak(Report& report, std::uint64_t bytes);

/// Stage inspect: crust inspect's figures of the result, with the exact input points.
void inspect_stage(const Mesh& mesh, PointStream& stream, Report& report);

/// Why the replay streams (decimate.stream_replay; auto: the whole mesh of `leaves` vertices
/// beyond the budget), "" when it runs in memory (always with translate_back, which needs
/// the whole mesh: logged).
std::string streamed_replay_reason(const Config& config, std::uint64_t leaves, bool translate_back);

/// Stage replay, streamed: into staged_vertices.bin and staged_faces.bin in `workdir`, a
/// checkpoint through `resume` after each region (replay_checkpoints.hpp); then, with
/// `exact_from`, stage input_positions: the vertices put back on their input points (into a
/// new file renamed over the first, so that the last checkpoint stays valid until then).
/// With the replay over the ranks the parts stay on the ranks and their exact positions are
/// restored there (restore_positions_on_ranks); then, with `kept` (rank 0 of a shared job
/// whose output the ranks write, a .ply), they stay (into `kept`; the result is empty), else
/// they are gathered on rank 0 (the result, after the positions).
StagedMesh streamed_replay_stage(const Mesh& reduced, const DecimationResult& decimation, const DiskGrid& grid,
                                 const std::filesystem::path& workdir, const std::vector<std::uint64_t>& stray,
                                 const Config& config, Report& report, ResumeState& resume, PointStream* exact_from,
                                 std::optional<StagedOnRanks>* kept = nullptr);

/// The replay over the ranks in the replay stage `stage` (shared_replay.cpp): the other
/// ranks called in for replay_on_ranks, its figures into `stage`; the parts stay on the ranks.
StagedOnRanks replay_parts_on_ranks(const Mesh& reduced, const DecimationResult& decimation, const DiskGrid& grid,
                                    const std::filesystem::path& workdir, const std::vector<std::uint64_t>& stray,
                                    const StreamedReplayParams& params, StageTimer& stage, ReplayStats& stats,
                                    StreamedReplayStats& streamed);
/// Their exact positions restored on the ranks (restore_positions_on_ranks), into `stage`.
void positions_on_ranks_stage(StagedOnRanks& mesh, const std::filesystem::path& input,
                              const std::filesystem::path& workdir, std::uint64_t window_bytes, StageTimer& stage);
/// The parts gathered on rank 0 into the staged files of `workdir` (gather_on_root), for an
/// output rank 0 writes; the seconds into `stage`.
StagedMesh gather_parts_stage(const StagedOnRanks& mesh, const std::filesystem::path& workdir, StageTimer& stage);

/// Whether a shared job's ranks write the output themselves (output.write_on_ranks, a .ply).
bool written_on_ranks(const Config& config, const std::filesystem::path& output);

/// The exact input positions of a mesh whose parts stay on the ranks (shared_positions.cpp):
/// every rank reads its share of `input` once into a table in `dir` and answers the other
/// ranks' requests for their vertices' records, window by window (`window_bytes` of requests
/// on a rank at most). Returns the vertices set over all ranks (rank 0), `figures` (rank 0):
/// every rank's (points: the vertices it set). An index that is no longer a finite record
/// fails on rank 0 naming the input, as restore_staged_positions. Collective.
std::uint64_t restore_positions_on_ranks(StagedOnRanks& mesh, const std::filesystem::path& input,
                                         const std::filesystem::path& dir, std::uint64_t window_bytes,
                                         std::vector<RankFigures>* figures);

/// The binary PLY of a mesh whose parts stay on the ranks (shared_ply.cpp) into `path` (rank
/// 0's; the others pass any): write_staged_ply's bytes of the whole mesh, every rank's
/// records written by that rank (MPI-IO) when every rank sees the file, else by rank 0 from
/// pieces sent to it. `ranks` (rank 0): every rank's figures (points: its records' bytes).
/// Collective.
struct PlyOnRanks {
  bool by_ranks = false;
  std::uint64_t bytes = 0;
  std::vector<RankFigures> ranks;
};
PlyOnRanks write_ply_on_ranks(const std::filesystem::path& path, const StagedOnRanks& mesh, const OutputParams& params);

/// Stages write and inspect of a mesh on the ranks (rank 0; shared_ply.cpp): the other ranks
/// called in for write_ply_on_ranks; the written file inspected in memory when it fits the
/// budget (else skipped, logged).
void write_on_ranks_stage(AtomicOutput& output, const StagedOnRanks& mesh, const Config& config, Report& report);
void inspect_on_ranks_stage(const AtomicOutput& output, const StagedOnRanks& mesh, PointStream& stream,
                            const Config& config, Report& report);

/// Stage write of a staged mesh: .ply streamed; .drc as a tileset when it would not fit the
/// budget (or output.tiles), else one file; other formats assembled in memory.
/// A tileset is written into `workdir`/tileset as the resumable step "tiles" (a checkpoint
/// after each batch of tiles), then moved into the output's temporary.
void write_staged_stage(AtomicOutput& output, const StagedMesh& staged, const std::filesystem::path& workdir,
                        const Config& config, Report& report, ResumeState& resume);

/// The written mesh's counts into the write stage and the report's summary; account_points.
void count_written_mesh(StageTimer& stage, Report& report, std::uint64_t vertices, std::uint64_t faces);

/// Whether crust inspect of a mesh of `vertices` fits the budget in memory (logged if not).
bool inspection_fits(std::uint64_t vertices, const Config& config);

/// Stage inspect of a staged mesh when it fits the budget in memory; else skipped (logged).
void inspect_staged_stage(const StagedMesh& staged, PointStream& stream, const Config& config, Report& report);

/// Test hook (tests/pipeline/test_changed_input.cpp): CRUST_DEBUG_PAUSE_BEFORE=STAGE:MS holds
/// the run for MS milliseconds before the step whose stages begin with STAGE.
void debug_pause_before(std::string_view stages);

}  // namespace crust
