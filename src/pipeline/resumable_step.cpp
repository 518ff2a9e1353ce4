// A resumable step of a run (resumable_step.hpp).
#include "pipeline/resumable_step.hpp"

#include <csignal>
#include <optional>
#include <spdlog/spdlog.h>

namespace crust::detail {

void run_resumable(const ResumableStep& step, ResumeState& resume, const Config& config, Report& report) {
  const std::string key = resume.key(step.name, config_values(config, step.depends));
  if (const std::optional<nlohmann::json> state = resume.reuse(step.name, key, report)) return step.load(*state);
  const std::size_t first_record = report.stages.size();
  step.run();
  const StepResult result = step.save();
  if (result.kept) resume.complete(step.name, key, result.files, report, first_record, result.state);
  debug_stop(config, step.name);
}

void debug_stop(const Config& config, const std::string& point) {
  if (config.run.debug_stop_after != point) return;
  spdlog::warn("run.debug_stop_after = {}: killing this process (SIGKILL)", point);
  spdlog::default_logger()->flush();
  std::raise(SIGKILL);
}

}  // namespace crust::detail
