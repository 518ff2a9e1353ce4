// The whole reconstruction as the user sees it (thesis Fig. 6.1):
//   grid (stream the input into the disk-backed grid in the work directory) -> load ->
//   prepare (recentre, duplicates) -> CRUST core -> repair -> assemble -> write.
// Later stages (denoising, decimation, replay) are steps added here.
#pragma once

#include <filesystem>
#include <string>

#include "crust/pipeline/config.hpp"
#include "crust/pipeline/report.hpp"
#include "crust/util/types.hpp"

namespace crust {

/// Reconstructs a mesh from points as read from `source`. Vertices that no triangle uses
/// are dropped (counted in the report); vertex_input_index maps vertices to file indices.
/// With `stray_points`, receives the cloud's input_index of the points removed as stray
/// components (outliers, to be left out of the replay too).
Mesh reconstruct_points(const PointCloud& cloud, const Config& config, Report& report, const std::string& source,
                        std::vector<std::uint64_t>* stray_points = nullptr);

/// Reads INPUT, reconstructs and writes OUTPUT. Fills `report`; with `inspect`, also its
/// inspection of the result (crust inspect's figures, with the input); with a
/// `report_path`, writes the report there as JSON; with `html_path`, the HTML report. Missing
/// directories above the outputs are created. Every output is created as a temporary before
/// the work (an unwritable path fails at once) and all are renamed into place together at
/// the end: after a failure or an interrupt none of them was changed.
void reconstruct_file(const std::filesystem::path& input, const std::filesystem::path& output,
                      const Config& config, Report& report, bool inspect = false,
                      const std::filesystem::path& report_path = {}, const std::filesystem::path& html_path = {});

/// Streams INPUT into its disk-backed grid in `workdir` (`crust grid`; created when
/// missing, kept): the points file and the cell directory. With knn_k > 0, then queries the
/// k nearest neighbours of every point, brick by brick within the memory budget (stage
/// "knn": queries per second, mean distance to the k-th neighbour). Fills `report`.
void build_grid_file(const std::filesystem::path& input, const std::filesystem::path& workdir, const Config& config,
                     Report& report, std::size_t knn_k = 0);

/// A rank other than 0 of `crust reconstruct` under mpirun (dist::shared_job): serves the
/// steps rank 0 calls it into (the grid, reading its share of `input`; the denoising, the
/// decimation and the replay, in its own work directory: the run's with ".rank-N" appended,
/// node-local when run.workdir is; the tiles) until rank 0 says there are no more. Returns
/// the exit status.
int serve_shared_job(const std::filesystem::path& input, const std::filesystem::path& output, const Config& config);

/// Where a run writing `output` keeps its work files: run.workdir, or beside the output.
std::filesystem::path work_directory_for(const std::filesystem::path& output, const Config& config);

/// The worker count a config asks for (0 = all hardware threads).
int effective_threads(const Config& config);

}  // namespace crust
