// The whole job's configuration: one struct made of the steps' parameters. Every key is
// declared once (config.cpp) with its type, default, valid range and description; TOML
// files and `--set key=value` fill it, unknown keys and bad values are errors.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "crust/core/crust_params.hpp"
#include "crust/decimate/decimate_params.hpp"
#include "crust/grid/grid_params.hpp"
#include "crust/io/output_params.hpp"
#include "crust/preprocess/preprocess_params.hpp"
#include "crust/repair/repair_params.hpp"

namespace crust {

struct RunParams {
  int threads = 0;           // 0 = all hardware threads
  std::string workdir;       // empty = default_work_directory(output) (work_directory.hpp)
  bool keep_workdir = false;
  // Take the steps a killed run completed from its work directory (resume.hpp); `crust run`
  // resumes by default (--restart: not), `crust reconstruct` with --resume.
  bool resume = false;
  std::string debug_stop_after;  // test hook: SIGKILL this process once this step is complete
  int debug_replay_parts = 0;    // test hook: one process replays streamed in this many parts, as as many ranks do
};

/// What a job file (`crust run JOB.toml`) processes. Relative paths are relative to the
/// job file's directory.
struct JobParams {
  std::vector<std::string> inputs;  // point files
  std::string output;               // file pattern ({stem} = input name without extension) or directory
  std::string report;               // JSON report pattern, empty for none
  std::string log;                  // log file (appended), empty for none
  std::string html;                 // HTML report; empty: report.html beside the first output; "none"
};

struct Config {
  JobParams job;
  RunParams run;
  GridParams grid;
  PreprocessParams preprocess;
  OutlierParams outliers;
  DenoiseParams denoise;
  DecimateParams decimate;
  CrustParams crust;
  RepairParams repair;
  OutputParams output;
};

/// Reads a TOML file into `config` (keys not in the file keep their values).
void load_config_file(const std::filesystem::path& path, Config& config);
/// Applies one `key=value` override; the value is parsed as TOML (bare words as strings).
void apply_override(const std::string& assignment, Config& config);
/// Every key with its default and description, as a valid TOML document.
std::string defaults_as_toml();
/// The values of `config`, as a TOML document (for reports and logs).
std::string config_as_toml(const Config& config);
/// All declared key names (dotted), in declaration order.
std::vector<std::string> config_keys();

}  // namespace crust
