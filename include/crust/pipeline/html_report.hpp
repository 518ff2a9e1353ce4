// The HTML run report: one self-contained page (report.html) that opens from file://
// offline, with the batch summary, each input's stages, memory over time, inspection figures
// and a 3D viewer of its output. The page is the run's JSON (crust-run format, below), the
// files it shows (base64) and the viewer bundle (src/viewer, built into build/viewer by npm
// and esbuild), concatenated; the viewer's JavaScript draws everything.
//
// crust-run JSON: {"crust_run": 1, "job": PATH, "created": ISO-8601, "memory_budget_bytes": N,
//   "items": [{"input", "output", "status" (ok, FAILED, skipped, busy), "error", "points",
//   "triangles", "seconds", "peak_rss_bytes", "output_bytes", "stages_reused": [...],
//   "rank", "report": the item's JSON report (Report::to_json) or null}], and for a job run on
//   several MPI ranks "ranks": [{"rank", "host", "items", "points", "seconds", "peak_rss_bytes",
//   "bytes_sent": what the rank sent to the others}]}
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace crust {

struct RunItemRecord {
  std::string input, output, status, error;
  double points = 0, triangles = 0, seconds = 0, peak_rss_bytes = 0, output_bytes = 0;
  std::vector<std::string> stages_reused;
  std::string report_json;  // Report::to_json(), empty when the item has none (failed, skipped)
  int rank = 0;             // the MPI rank that ran it (0 in one process)
  std::string settings;     // the key of the settings that made its output (a changed one re-runs it)
};

/// What one rank of an MPI job did (crust run under mpirun).
struct RankRecord {
  int rank = 0;
  std::string host;
  double items = 0, points = 0, seconds = 0, peak_rss_bytes = 0, bytes_sent = 0;
};

struct RunRecord {
  std::string job;  // the job file, empty for `crust reconstruct`
  std::uint64_t memory_budget_bytes = 0;
  std::vector<RunItemRecord> items;
  std::vector<RankRecord> ranks;  // empty in one process
};

/// One item as crust-run JSON holds it, and back (the ranks of a job send theirs to rank 0).
std::string run_item_json(const RunItemRecord& item);
RunItemRecord run_item_from_json(const std::string& json);

/// The run as crust-run JSON (created now).
std::string run_json(const RunRecord& run);

/// The viewer bundle the page inlines: $CRUST_VIEWER, else viewer/crust-report.js beside the
/// executable or in the build folder it was built in; empty when none exists.
std::filesystem::path viewer_bundle_path();

/// Writes the page to `html` (atomically) from `json_text`: crust-run JSON, or one item's JSON
/// report (crust reconstruct --report), which becomes a run of one item. Embeds each item's
/// output mesh (.drc, .ply, a tileset's tiles; .off and .obj as binary PLY) up to
/// kEmbedMaxBytes, and its input points up to kOverlayMaxPoints; what is left out is listed
/// with the reason. `source` names the JSON in error messages.
void write_html_report(const std::filesystem::path& html, const std::string& json_text, const std::string& source);
/// The page write_html_report writes, as text; with `mesh_file`, the (one) item's mesh is
/// embedded from there (the output's temporary, before a run's outputs are renamed into place
/// together).
std::string html_report_page(const std::filesystem::path& html, const std::string& json_text, const std::string& source,
                             const std::filesystem::path& mesh_file = {});

/// `crust report PATH [-o OUT]`: PATH is a run directory (its crust-run.json) or a JSON report
/// (crust-run or one item's); OUT defaults to report.html beside the JSON. Returns OUT.
std::filesystem::path regenerate_html_report(const std::filesystem::path& path, const std::filesystem::path& out = {});

/// The file name of the run JSON that `crust run` writes beside report.html.
inline constexpr const char* kRunJsonName = "crust-run.json";

}  // namespace crust
