// Renders crust::Progress: on a terminal one live line (stage, percentage, rate, ETA) kept
// below the log lines; otherwise a log line every few seconds for stages that run long.
#pragma once

#include <atomic>
#include <memory>
#include <spdlog/sinks/sink.h>
#include <thread>

#include "crust/util/progress.hpp"

namespace crust::cli {

/// The log sink for stderr; on a terminal it clears the live line before each message.
std::shared_ptr<spdlog::sinks::sink> make_stderr_sink(bool terminal);

class ProgressDisplay {
 public:
  /// Renders `progress` (the run's; it must outlive the display) when `enabled`.
  ProgressDisplay(const Progress& progress, bool terminal, bool enabled);
  ~ProgressDisplay();
  ProgressDisplay(const ProgressDisplay&) = delete;
  ProgressDisplay& operator=(const ProgressDisplay&) = delete;

 private:
  void loop();
  const Progress& progress_;
  bool terminal_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace crust::cli
