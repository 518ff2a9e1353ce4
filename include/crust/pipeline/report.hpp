// The run report: one record per stage (seconds and counts) and the memory peaks; this is
// the thesis's Table 11.1 for our code. Stages log one spdlog line each.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "crust/pipeline/stages.hpp"
#include "crust/util/memory.hpp"
#include "crust/util/progress.hpp"

namespace crust {

class AtomicOutput;

struct StageRecord {
  std::string name;
  double start = 0;  // seconds since the report's start
  double seconds = 0;
  bool reused = false;  // taken from the work directory by a resumed run (resume.hpp)
  std::vector<std::pair<std::string, double>> counts;
};

struct Report {
  std::string input;
  std::string output;
  std::vector<StageRecord> stages;
  std::uint64_t peak_rss_bytes = 0;
  std::uint64_t peak_private_bytes = 0;
  std::vector<std::pair<std::string, double>> summary;  // totals: points, triangles, ...
  std::string inspection_json;  // one JSON object (crust inspect), empty when not inspected
  std::uint64_t memory_budget_bytes = 0;  // grid.memory_budget as resolved, 0 when unknown
  MemorySeries memory;                    // sampled during the run, for the HTML report's plot
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();
  Progress* progress = nullptr;  // where the stages report their progress (not in the JSON)

  const StageRecord* stage(const std::string& name) const;
  double count(const std::string& stage, const std::string& key, double fallback = -1) const;
  std::string to_json() const;
  /// The stage table as text (stage, seconds, share of the total), like the thesis's Table 11.1.
  std::string stage_table() const;
  void write_json(const std::string& path) const;  // atomic
  /// Into an output's temporary, without renaming it into place (OutputSet commits it).
  void write_json(const AtomicOutput& output) const;
};

/// Times one stage; on finish() (or destruction) it appends the record and logs it.
class StageTimer;

/// `text` as a JSON string literal (quoted, escaped).
std::string json_quote(std::string_view text);

/// Records a stats struct's counts (its each(f) calls f(name, value) per count) in a stage.
template <class Stats>
void record(StageTimer& stage, const Stats& stats);

class StageTimer {
 public:
  /// Times the stage `id` (named by the stage list, stages.hpp).
  StageTimer(Report& report, StageId id);
  ~StageTimer();
  StageTimer(const StageTimer&) = delete;
  StageTimer& operator=(const StageTimer&) = delete;
  void count(const std::string& key, double value);
  void finish();

 private:
  Report& report_;
  StageRecord record_;
  std::chrono::steady_clock::time_point start_;
  bool done_ = false;
};

template <class Stats>
void record(StageTimer& stage, const Stats& stats) {
  stats.each([&stage](const char* name, auto value) { stage.count(name, static_cast<double>(value)); });
}

}  // namespace crust
