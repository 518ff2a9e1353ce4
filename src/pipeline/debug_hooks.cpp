// Test hooks of the run (run_stages.hpp).
#include <chrono>
#include <cstdlib>
#include <string_view>
#include <thread>

#include <spdlog/spdlog.h>

#include "pipeline/run_stages.hpp"

namespace crust {

/// Test hook (tests/pipeline/test_changed_input.cpp): CRUST_DEBUG_PAUSE_BEFORE=STAGE:MS holds
/// the run for MS milliseconds before the step whose stages begin with STAGE, announced in
/// the log, so that a test can change the input then.
void debug_pause_before(std::string_view stages) {
  const char* hook = std::getenv("CRUST_DEBUG_PAUSE_BEFORE");
  if (!hook) return;
  const std::string_view spec(hook);
  const std::size_t colon = spec.find(':');
  const std::string_view stage = spec.substr(0, colon);
  if (colon == std::string_view::npos || stage.empty() || stages.substr(0, stages.find(' ')) != stage) return;
  spdlog::info("test hook: pausing before {}", stage);
  std::this_thread::sleep_for(std::chrono::milliseconds(std::atol(hook + colon + 1)));
}

}  // namespace crust
