// The decimation's level checkpoints (decimation_checkpoints.hpp).
#include "pipeline/decimation_checkpoints.hpp"
#include "pipeline/resumable_step.hpp"

#include <algorithm>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace crust::detail {

namespace {

nlohmann::json level_json(const DecimationLevel& l) {
  return {{"iterations", l.iterations}, {"next_id", l.next_id}, {"merges_bytes", l.merges_bytes},
          {"level_directory", l.level_directory}, {"stopped", l.stopped}};
}

DecimationLevel level_of(const nlohmann::json& j) {
  return {j.at("iterations").get<std::size_t>(), j.at("next_id").get<std::uint64_t>(),
          j.at("merges_bytes").get<std::uint64_t>(), j.at("level_directory").get<std::string>(),
          j.at("stopped").get<bool>()};
}

}  // namespace

DecimationCheckpoints decimation_checkpoints(ResumeState& resume, const std::filesystem::path& workdir,
                                             const Config& config) {
  DecimationCheckpoints c;
  if (const std::optional<nlohmann::json> state = resume.partial()) c.resume_from = level_of(*state);
  c.level_done = [&resume, workdir, &config](const DecimationLevel& l) {
    std::vector<std::string> level;
    for (const auto& e : std::filesystem::directory_iterator(workdir / l.level_directory))
      if (e.is_regular_file()) level.push_back(l.level_directory + "/" + e.path().filename().string());
    std::sort(level.begin(), level.end());
    resume.checkpoint(level, level_json(l), {"merges.bin", "nodes.bin"});  // the merge graph only grows
    debug_stop(config, "decimate-level-" + std::to_string(l.iterations));
  };
  return c;
}

}  // namespace crust::detail
