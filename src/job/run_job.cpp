// Runs the items of a job file.
#include "crust/job.hpp"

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

}  // namespace

std::vector<JobItem> job_items(const JobParams& job, const std::filesystem::path& base_dir) {
  if (job.inputs.empty()) throw config_error("the job names no inputs (key 'inputs')");
  if (job.output.empty()) throw config_error("the job names no output (key 'output')");
  std::vector<JobItem> items;
  for (const auto& in : job.inputs) {
    JobItem item;
    item.input = resolve(base_dir, in);
    const std::string stem = item.input.stem().string();
    std::string out = job.output;
    const std::filesystem::path out_path = resolve(base_dir, out);
    if (out.back() == '/' || std::filesystem::is_directory(out_path)) out += "/{stem}.ply";
    item.output = resolve(base_dir, replace_all(out, "{stem}", stem));
    if (!job.report.empty()) item.report = resolve(base_dir, replace_all(job.report, "{stem}", stem));
    items.push_back(std::move(item));
  }
  if (items.size() > 1)
    for (std::size_t i = 1; i < items.size(); ++i)
      if (items[i].output == items[0].output)
        throw config_error("several inputs write to " + items[0].output.string() + ": put {stem} in 'output'");
  return items;
}

int run_job(const std::filesystem::path& job_file, const Config& config) {
  const auto items = job_items(config.job, job_file.parent_path());
  int failed = 0;
  for (const auto& item : items) {
    try {
      std::filesystem::create_directories(item.output.parent_path());
      Report report;
      reconstruct_file(item.input, item.output, config, report, !item.report.empty());
      if (!item.report.empty()) report.write_json(item.report.string());
      spdlog::info("{} -> {} ({} vertices, {} triangles)", item.input.string(), item.output.string(),
                   report.count("assemble", "vertices"), report.count("assemble", "triangles"));
    } catch (const Error& e) {
      ++failed;
      spdlog::error("{}", e.what());
    }
  }
  return failed;
}

}  // namespace crust
