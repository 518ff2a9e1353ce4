// Every input point accounted for (issue 16): a vertex of the output, or not, with its reason.
#include "pipeline/run_stages.hpp"

#include <spdlog/spdlog.h>

#include "crust/util/memory.hpp"

namespace crust {

namespace {

double summary_value(const Report& report, const std::string& key) {
  for (const auto& [k, v] : report.summary)
    if (k == key) return v;
  return 0;
}

}  // namespace

void account_points(Report& report) {
  const double in_file = report.count("grid", "points_in_file", 0);
  // a pinched vertex split by the last check is one input point in two vertices
  const double vertices = summary_value(report, "vertices") - report.count("manifold", "vertices_split", 0);
  const double nonfinite = report.count("grid", "dropped_nonfinite", 0);
  const double outliers = report.count("outliers", "removed", 0);
  double duplicates = 0, stray = 0, not_placed = 0;
  if (report.stage("replay")) {  // the reduced set's duplicates, strays and left-out points are under these
    stray = report.count("replay", "left_out_leaves", 0);
    not_placed = report.count("replay", "missing_leaves", 0) - stray;
  } else {
    duplicates = report.count("prepare", "duplicates_merged", 0);
    stray = report.count("stray_components", "stray_points", 0);
    not_placed = report.count("assemble", "unused_points", 0) - stray;
  }
  double unaccounted = in_file - vertices - nonfinite - outliers - duplicates - stray - not_placed;
  // A preview (decimate.replay = false) writes the reduced mesh: the rest were merged.
  const double decimated = report.stage("decimate") && !report.stage("replay") ? unaccounted : 0;
  unaccounted -= decimated;
  report.summary.insert(report.summary.end(), {{"not_vertex_nonfinite", nonfinite},
                                               {"not_vertex_outlier", outliers},
                                               {"not_vertex_duplicate", duplicates},
                                               {"not_vertex_stray", stray},
                                               {"not_vertex_not_placed", not_placed},
                                               {"not_vertex_decimated", decimated},
                                               {"not_vertex_unaccounted", unaccounted}});
  spdlog::info("points: {} in the file, {} vertices; not vertices: {} non-finite, {} outliers, {} exact duplicates "
               "merged, {} in stray components, {} left out by the reconstruction{}",
               in_file, vertices, nonfinite, outliers, duplicates, stray, not_placed,
               decimated > 0 ? fmt::format(", {} merged by the decimation (no replay)", decimated) : "");
  if (report.stage("denoise") && report.count("denoise", "moved_sampled", 0) > 0) {
    const double moved = report.count("denoise", "points_moved", 0);
    report.summary.insert(report.summary.end(), {{"points_moved", moved},
                                                 {"median_move", report.count("denoise", "median_move", 0)},
                                                 {"max_move", report.count("denoise", "max_move", 0)}});
    spdlog::info("points: {:.0f} of them moved by the denoising, by {:.3g} at the median{}", moved,
                 report.count("denoise", "median_move", 0),
                 moved < vertices ? "; the other vertices are where they were measured" : "");
  }
  if (unaccounted != 0)
    spdlog::warn("points: {} of the input's points are neither vertices nor counted for a reason", unaccounted);
}

void record_work_directory_peak(Report& report, std::uint64_t bytes) {
  const double points = report.count("grid", "points_in_file", 0);
  const double per_point = points > 0 ? static_cast<double>(bytes) / points : 0;
  report.summary.insert(report.summary.end(),
                        {{"workdir_peak_bytes", static_cast<double>(bytes)}, {"workdir_bytes_per_point", per_point}});
  spdlog::info("work directory: peak {} ({:.0f} bytes per input point)", format_byte_size(bytes), per_point);
}

}  // namespace crust
