// The job's items: its input patterns expanded, each input's output and report paths.
#include <fnmatch.h>

#include <algorithm>

#include "crust/pipeline/job.hpp"
#include "crust/util/error.hpp"

namespace crust {
namespace {

std::string replace_all(std::string text, const std::string& what, const std::string& with) {
  for (auto pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + with.size()))
    text.replace(pos, what.size(), with);
  return text;
}

// A pattern with * ? or [ in its file name matches the files of its directory (sorted);
// other entries are taken as they are (a missing file fails later, with its name).
std::vector<std::filesystem::path> expand(const std::filesystem::path& pattern) {
  const std::string name = pattern.filename().string();
  if (name.find_first_of("*?[") == std::string::npos) return {pattern};
  std::vector<std::filesystem::path> found;
  std::error_code ec;
  const std::filesystem::path dir = pattern.parent_path().empty() ? "." : pattern.parent_path();
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec))
    if (entry.is_regular_file(ec) && ::fnmatch(name.c_str(), entry.path().filename().c_str(), 0) == 0)
      found.push_back(entry.path());
  if (found.empty()) throw config_error("inputs: no file matches " + pattern.string());
  std::sort(found.begin(), found.end());
  return found;
}

/// The placeholders an output or report pattern may use.
constexpr const char* kPlaceholders[] = {"{stem}"};

void check_placeholders(const std::string& key, const std::string& pattern) {
  for (auto open = pattern.find('{'); open != std::string::npos; open = pattern.find('{', open + 1)) {
    const auto close = pattern.find('}', open);
    const std::string name = pattern.substr(open, close == std::string::npos ? std::string::npos : close - open + 1);
    if (std::find(std::begin(kPlaceholders), std::end(kPlaceholders), name) != std::end(kPlaceholders)) continue;
    std::string valid;
    for (const char* p : kPlaceholders) valid += (valid.empty() ? "" : ", ") + std::string(p);
    throw config_error(key + " = '" + pattern + "': unknown placeholder " + name + " (valid: " + valid + ")");
  }
}

}  // namespace

std::filesystem::path resolve_job_path(const std::filesystem::path& base, const std::string& p) {
  const std::filesystem::path path(p);
  return path.is_absolute() ? path : (base / path).lexically_normal();
}

std::vector<JobItem> job_items(const JobParams& job, const std::filesystem::path& base_dir) {
  if (job.inputs.empty()) throw config_error("the job names no inputs (key 'inputs')");
  if (job.output.empty()) throw config_error("the job names no output (key 'output')");
  check_placeholders("output", job.output);
  check_placeholders("report", job.report);
  std::vector<JobItem> items;
  for (const auto& pattern : job.inputs)
    for (const auto& input : expand(resolve_job_path(base_dir, pattern))) {
      JobItem item;
      item.input = input;
      const std::string stem = item.input.stem().string();
      std::string out = job.output;
      std::error_code ec;  // a path the system refuses (too long, say) is no directory: its error comes later
      if (out.back() == '/' || std::filesystem::is_directory(resolve_job_path(base_dir, out), ec)) out += "/{stem}.ply";
      item.output = resolve_job_path(base_dir, replace_all(out, "{stem}", stem));
      if (!job.report.empty()) item.report = resolve_job_path(base_dir, replace_all(job.report, "{stem}", stem));
      items.push_back(std::move(item));
    }
  for (std::size_t i = 0; i < items.size(); ++i)
    for (std::size_t j = i + 1; j < items.size(); ++j)
      if (items[i].output == items[j].output)
        throw config_error("several inputs write to " + items[i].output.string() + ": put {stem} in 'output'");
  return items;
}

}  // namespace crust
