// Job files: `crust run JOB.toml` reconstructs every input the job names into its output
// pattern, with the job's pipeline parameters.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "crust/pipeline/config.hpp"
#include "crust/util/progress.hpp"

namespace crust {

struct JobItem {
  std::filesystem::path input;
  std::filesystem::path output;
  std::filesystem::path report;  // empty for none
};

/// Resolves the job's inputs and output pattern: relative paths against `base_dir`, input
/// file names with * ? [ are glob patterns (sorted matches), `{stem}` is replaced by the
/// input's file name without extension; an output that is a directory (existing, or
/// written with a trailing '/') receives `{stem}.ply`.
std::vector<JobItem> job_items(const JobParams& job, const std::filesystem::path& base_dir);

/// A path of a job file: `p` itself when absolute, else relative to `base` (the job file's folder).
std::filesystem::path resolve_job_path(const std::filesystem::path& base, const std::string& p);

/// job_items() of a job file, checked before any work: no output, report, log or work
/// directory of the job lands on one of its inputs or on the job file, and no two outputs
/// are one file (path_checks.hpp). Errors name the job file.
std::vector<JobItem> checked_job_items(const std::filesystem::path& job_file, const Config& config);

/// Runs every item one after another; a failed item is logged and the others go on; an
/// item whose output is newer than its input is skipped unless `force`. Logs a summary
/// table (input, status, points, triangles, seconds, peak memory, output size).
/// Returns the number of failed items.
int run_job(const std::filesystem::path& job_file, const Config& config, bool force = false,
            Progress* progress = nullptr);

}  // namespace crust
