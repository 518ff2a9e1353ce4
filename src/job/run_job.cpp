// Runs the items of a job file, one after another; a failure is logged and the batch goes on.
#include "crust/job.hpp"

#include <algorithm>
#include <chrono>
#include <fnmatch.h>
#include <spdlog/spdlog.h>

#include "crust/error.hpp"
#include "crust/pipeline.hpp"

namespace crust {
namespace {

std::string replace_all(std::string text, const std::string& what, const std::string& with) {
  for (auto pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + with.size()))
    text.replace(pos, what.size(), with);
  return text;
}

std::filesystem::path resolve(const std::filesystem::path& base, const std::string& p) {
  const std::filesystem::path path(p);
  return path.is_absolute() ? path : (base / path).lexically_normal();
}

// A pattern with * ? or [ in its file name matches the files of its directory (sorted);
// other entries are taken as they are (a missing file fails later, with its name).
std::vector<std::filesystem::path> expand(const std::filesystem::path& pattern) {
  const std::string name = pattern.filename().string();
  if (name.find_first_of("*?[") == std::string::npos) return {pattern};
  std::vector<std::filesystem::path> found;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(pattern.parent_path(), ec))
    if (entry.is_regular_file() && ::fnmatch(name.c_str(), entry.path().filename().c_str(), 0) == 0)
      found.push_back(entry.path());
  if (found.empty()) throw config_error("inputs: no file matches " + pattern.string());
  std::sort(found.begin(), found.end());
  return found;
}

bool up_to_date(const JobItem& item) {
  std::error_code ec;
  const auto out = std::filesystem::last_write_time(item.output, ec);
  if (ec) return false;
  const auto in = std::filesystem::last_write_time(item.input, ec);
  return !ec && out >= in;
}

struct Outcome {
  std::string input, status;
  double points = 0, triangles = 0, seconds = 0, peak = 0, bytes = 0;
};

void log_summary(const std::vector<Outcome>& rows) {
  spdlog::info("{:<40} {:>8} {:>11} {:>11} {:>9} {:>10} {:>11}", "input", "status", "points", "triangles",
               "seconds", "peak MiB", "output MiB");
  for (const Outcome& r : rows)
    spdlog::info("{:<40} {:>8} {:>11.0f} {:>11.0f} {:>9.2f} {:>10.0f} {:>11.2f}", r.input, r.status, r.points,
                 r.triangles, r.seconds, r.peak / (1 << 20), r.bytes / (1 << 20));
}

}  // namespace

std::vector<JobItem> job_items(const JobParams& job, const std::filesystem::path& base_dir) {
  if (job.inputs.empty()) throw config_error("the job names no inputs (key 'inputs')");
  if (job.output.empty()) throw config_error("the job names no output (key 'output')");
  std::vector<JobItem> items;
  for (const auto& pattern : job.inputs)
    for (const auto& input : expand(resolve(base_dir, pattern))) {
      JobItem item;
      item.input = input;
      const std::string stem = item.input.stem().string();
      std::string out = job.output;
      if (out.back() == '/' || std::filesystem::is_directory(resolve(base_dir, out))) out += "/{stem}.ply";
      item.output = resolve(base_dir, replace_all(out, "{stem}", stem));
      if (!job.report.empty()) item.report = resolve(base_dir, replace_all(job.report, "{stem}", stem));
      items.push_back(std::move(item));
    }
  for (std::size_t i = 0; i < items.size(); ++i)
    for (std::size_t j = i + 1; j < items.size(); ++j)
      if (items[i].output == items[j].output)
        throw config_error("several inputs write to " + items[i].output.string() + ": put {stem} in 'output'");
  return items;
}

int run_job(const std::filesystem::path& job_file, const Config& config, bool force) {
  const auto items = job_items(config.job, job_file.parent_path());
  std::vector<Outcome> rows;
  int failed = 0;
  for (const auto& item : items) {
    Outcome row{item.input.filename().string(), "ok"};
    if (!force && up_to_date(item)) {
      spdlog::info("{}: {} is newer, skipped (--force redoes it)", item.input.string(), item.output.string());
      row.status = "skipped";
      rows.push_back(row);
      continue;
    }
    const auto start = std::chrono::steady_clock::now();
    try {
      std::filesystem::create_directories(item.output.parent_path());
      Report report;
      Config item_config = config;
      if (!config.run.workdir.empty()) {  // relative to the job file, one per input when several
        std::filesystem::path dir = resolve(job_file.parent_path(), config.run.workdir);
        if (items.size() > 1) dir /= item.output.stem().string() + ".crust-work";
        item_config.run.workdir = dir.string();
      }
      reconstruct_file(item.input, item.output, item_config, report, !item.report.empty());
      if (!item.report.empty()) report.write_json(item.report.string());
      spdlog::info("{} -> {} ({} vertices, {} triangles)\n{}", item.input.string(), item.output.string(),
                   report.count("write", "vertices"), report.count("write", "triangles"), report.stage_table());
      row.points = report.count("prepare", "points", 0);
      row.triangles = report.count("write", "triangles", 0);
      row.peak = static_cast<double>(report.peak_rss_bytes);
      row.bytes = static_cast<double>(std::filesystem::file_size(item.output));
    } catch (const Error& e) {
      ++failed;
      row.status = "FAILED";
      spdlog::error("{}", e.what());
    }
    row.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    rows.push_back(row);
  }
  if (rows.size() > 1 || failed) log_summary(rows);
  return failed;
}

}  // namespace crust
