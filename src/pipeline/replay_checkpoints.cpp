// The streamed replay's region checkpoints (replay_checkpoints.hpp).
#include "pipeline/replay_checkpoints.hpp"

#include <string>

#include <nlohmann/json.hpp>

#include "pipeline/resumable_step.hpp"

namespace crust::detail {

StreamedReplayCheckpoints replay_checkpoints(ResumeState& resume, const std::filesystem::path& workdir,
                                             const Config& config) {
  StreamedReplayCheckpoints c;
  c.state_files = {workdir / "replay-state-0.bin", workdir / "replay-state-1.bin"};
  if (const std::optional<nlohmann::json> state = resume.partial())
    c.resume_from = workdir / state->at("state_file").get<std::string>();
  c.region_done = [&resume, &config](std::uint32_t regions, const std::filesystem::path& file) {
    const std::string name = file.filename().string();
    // The staged files only grow: recorded by what each region appended.
    resume.checkpoint({name}, {{"regions", regions}, {"state_file", name}}, {kStagedVerticesFile, kStagedFacesFile});
    debug_stop(config, "replay-region-" + std::to_string(regions));
  };
  return c;
}

}  // namespace crust::detail
