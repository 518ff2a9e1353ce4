// Runs the items of a job file, one after another; a failure is logged and the batch goes on.
// Under mpirun every rank runs its share of the items (job_ranks.hpp) and rank 0 reports.
#include "crust/pipeline/job.hpp"
#include "crust/pipeline/work_directory.hpp"

#include <algorithm>
#include <chrono>
#include <map>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "crust/io/tileset.hpp"
#include "crust/pipeline/html_report.hpp"
#include "crust/pipeline/resume.hpp"
#include "crust/util/atomic_file.hpp"
#include "crust/util/checksum.hpp"
#include "crust/util/error.hpp"
#include "crust/util/interrupt.hpp"
#include "crust/util/memory.hpp"
#include "crust/pipeline/path_checks.hpp"
#include "crust/pipeline/pipeline.hpp"
#include "crust/dist/ranks.hpp"
#include "pipeline/job_ranks.hpp"
#include "pipeline/run_stages.hpp"
#include "crust/dist/collectives.hpp"

namespace crust {
namespace {

/// The item's work directory: run.workdir relative to the job file, one per input when several.
std::filesystem::path item_work_directory(const JobItem& item, const Config& config,
                                          const std::filesystem::path& job_dir, std::size_t items) {
  if (config.run.workdir.empty()) return work_directory_for(item.output, config);
  std::filesystem::path dir = resolve_job_path(job_dir, config.run.workdir);
  if (items > 1) dir /= item.output.stem().string() + ".crust-work";
  return dir;
}

/// The job's HTML report: job.html relative to the job file, report.html beside the first
/// output by default, none for "none".
std::filesystem::path html_report_path(const std::filesystem::path& job_file, const Config& config,
                                       const std::vector<JobItem>& items) {
  if (config.job.html == "none" || items.empty()) return {};
  if (config.job.html.empty()) return items.front().output.parent_path() / "report.html";
  return resolve_job_path(job_file.parent_path(), config.job.html);
}

std::filesystem::path run_json_path(const std::filesystem::path& html) { return html.parent_path() / kRunJsonName; }

/// Before any work: no output, report or log of the job lands on an input or on the job file.
void check_job_paths(const std::filesystem::path& job_file, const Config& config, const std::vector<JobItem>& items) {
  RunPaths paths;
  paths.reads.push_back({"job file", job_file});
  for (const JobItem& item : items) paths.reads.push_back({"input", item.input});
  for (const JobItem& item : items) {
    paths.writes.push_back({"output", item.output});
    paths.writes.push_back({"report", item.report});
    paths.work_directories.push_back(item_work_directory(item, config, job_file.parent_path(), items.size()));
    paths.replaced_directories.push_back(tileset_directory(item.output));  // empty unless .drc
  }
  if (!config.job.log.empty()) paths.writes.push_back({"log", resolve_job_path(job_file.parent_path(), config.job.log)});
  if (const std::filesystem::path html = html_report_path(job_file, config, items); !html.empty()) {
    paths.writes.push_back({"HTML report", html});
    paths.writes.push_back({"run JSON", run_json_path(html)});
  }
  check_run_paths(paths);
}

/// What an earlier run wrote for the item: its output, or the tileset a .drc output became.
std::filesystem::path written_output(const JobItem& item) {
  std::error_code ec;
  const std::filesystem::path tiles = tileset_directory(item.output);
  if (!tiles.empty() && !std::filesystem::exists(item.output, ec) && std::filesystem::exists(tiles / "tileset.json", ec))
    return tiles;
  return item.output;
}

bool up_to_date(const JobItem& item) {
  std::error_code ec;
  const std::filesystem::path written = written_output(item);
  const auto out = std::filesystem::last_write_time(std::filesystem::is_directory(written, ec) ? written / "tileset.json" : written, ec);
  if (ec) return false;
  const auto in = std::filesystem::last_write_time(item.input, ec);
  return !ec && out >= in;
}

void log_summary(const std::vector<RunItemRecord>& rows, bool ranks) {
  spdlog::info("{:<40} {:>8} {:>11} {:>11} {:>9} {:>10} {:>11}{}  {}", "input", "status", "points", "triangles",
               "seconds", "peak MiB", "output MiB", ranks ? "  rank" : "", "stages reused");
  for (const RunItemRecord& r : rows) {
    std::string reused;
    for (const std::string& s : r.stages_reused) reused += (reused.empty() ? "" : " ") + s;
    spdlog::info("{:<40} {:>8} {:>11.0f} {:>11.0f} {:>9.2f} {:>10.0f} {:>11.2f}{}  {}",
                 std::filesystem::path(r.input).filename().string(), r.status, r.points, r.triangles, r.seconds,
                 r.peak_rss_bytes / (1 << 20), r.output_bytes / (1 << 20), ranks ? fmt::format(" {:>5}", r.rank) : "",
                 reused.empty() ? "-" : reused);
  }
}

/// Per rank of an MPI job: its host, inputs, points, seconds, peak memory and bytes sent.
void log_ranks(const std::vector<RankRecord>& ranks) {
  spdlog::info("{:>5} {:<20} {:>7} {:>11} {:>9} {:>10} {:>10}", "rank", "host", "inputs", "points", "seconds",
               "peak MiB", "sent KiB");
  for (const RankRecord& r : ranks)
    spdlog::info("{:>5} {:<20} {:>7.0f} {:>11.0f} {:>9.2f} {:>10.0f} {:>10.1f}", r.rank, r.host, r.items, r.points,
                 r.seconds, r.peak_rss_bytes / (1 << 20), r.bytes_sent / 1024);
}

/// The item's JSON report from an earlier run, for a skipped item's row of the HTML report.
std::string earlier_report(const JobItem& item) {
  std::error_code ec;
  if (item.report.empty() || !std::filesystem::exists(item.report, ec)) return {};
  return read_file_bytes(item.report, "report");
}

/// crust-run.json and the page beside it.
void write_run_reports(const std::filesystem::path& html, const std::filesystem::path& job_file, const Config& config,
                       std::vector<RunItemRecord> rows, std::vector<RankRecord> ranks) {
  RunRecord run{std::filesystem::absolute(job_file).string(), resolve_memory_budget(config.grid.memory_budget),
                std::move(rows), std::move(ranks)};
  const std::string json = run_json(run);
  write_file_atomically(run_json_path(html), json, "run's JSON");
  write_html_report(html, json, run_json_path(html).string());
  spdlog::info("report: {}", html.string());
}

/// The key of the settings an item's output depends on: every key but the run's own
/// (threads, work directory, resume) and the job's reports.
std::string settings_key(const Config& config) {
  const std::string values = config_values(
      config, {"grid.", "outliers.", "preprocess.", "denoise.", "decimate.", "crust.", "repair.", "output."});
  return checksum_hex(bytes_checksum(values));
}

/// The items of the job's earlier crust-run.json by output (none when there is none).
std::map<std::string, RunItemRecord> earlier_items(const std::filesystem::path& html) {
  std::map<std::string, RunItemRecord> items;
  std::error_code ec;
  if (html.empty() || !std::filesystem::exists(run_json_path(html), ec)) return items;
  try {
    const nlohmann::json run = nlohmann::json::parse(read_file_bytes(run_json_path(html), "run's JSON"));
    for (const auto& item : run.value("items", nlohmann::json::array())) {
      RunItemRecord r = run_item_from_json(item.dump());
      items.emplace(r.output, std::move(r));
    }
  } catch (const std::exception& e) {
    spdlog::warn("{}: cannot read the earlier run's figures ({})", run_json_path(html).string(), e.what());
  }
  return items;
}

bool failed(const RunItemRecord& row) { return row.status == "FAILED" || row.status == "busy"; }

/// One input of the job: skipped when up to date, else reconstructed; a failure is its row's.
RunItemRecord run_item(const JobItem& item, std::size_t items, const std::filesystem::path& job_file,
                       const Config& config, const std::filesystem::path& html, bool force, Progress* progress,
                       const std::map<std::string, RunItemRecord>& earlier) {
  RunItemRecord row;
  row.input = std::filesystem::absolute(item.input).string();  // crust report works from anywhere
  row.output = std::filesystem::absolute(written_output(item)).string();
  row.status = "ok";
  const std::string settings = settings_key(config);
  row.settings = settings;
  const auto before = earlier.find(row.output);
  const RunItemRecord* last = before == earlier.end() ? nullptr : &before->second;
  const bool newer = !force && up_to_date(item);
  if (newer && last && !last->settings.empty() && last->settings != settings) {
    spdlog::info("{}: {} was made with other settings: made again", item.input.string(),
                 written_output(item).string());
  } else if (newer) {
    spdlog::info("{}: {} is newer, skipped (--force redoes it)", item.input.string(), written_output(item).string());
    if (last && last->status == "ok") row = *last;  // its figures from the run that made it
    row.status = "skipped";
    row.settings = settings;
    if (row.report_json.empty()) row.report_json = earlier_report(item);
    row.stages_reused.clear();
    return row;
  }
  const auto start = std::chrono::steady_clock::now();
  set_interrupt_exit_status(-1);  // an interrupt from here on stops an unfinished item
  try {
    Report report;
    report.progress = progress;
    Config item_config = config;
    item_config.run.workdir = item_work_directory(item, config, job_file.parent_path(), items).string();
    reconstruct_file(item.input, item.output, item_config, report, !item.report.empty() || !html.empty(), item.report);
    spdlog::info("{} -> {} ({} vertices, {} triangles)\n{}", item.input.string(), report.output,
                 report.count("write", "vertices"), report.count("write", "triangles"), report.stage_table());
    row.points = report.count("prepare", "points", 0);
    row.triangles = report.count("write", "triangles", 0);
    row.peak_rss_bytes = static_cast<double>(report.peak_rss_bytes);
    row.output = std::filesystem::absolute(report.output).string();  // the tileset's directory when tiled
    row.output_bytes = static_cast<double>(output_bytes(row.output));
    row.report_json = report.to_json();
    for (const StageRecord& stage : report.stages)
      if (stage.reused) row.stages_reused.push_back(stage.name);
  } catch (const Error& e) {
    row.status = e.kind() == Error::Kind::busy ? "busy" : "FAILED";
    row.error = e.what();
    if (e.kind() == Error::Kind::busy) {
      spdlog::warn("{}: skipped: {}", item.input.string(), e.what());
    } else {
      spdlog::error("{}", e.what());
    }
  }
  row.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return row;
}

}  // namespace

std::vector<JobItem> checked_job_items(const std::filesystem::path& job_file, const Config& config) {
  try {
    std::vector<JobItem> items = job_items(config.job, job_file.parent_path());
    check_job_paths(job_file, config, items);
    return items;
  } catch (const Error& e) {
    throw Error(e.kind(), job_file.string() + ": " + e.what());
  }
}

namespace {

/// An input all ranks share (detail::kEveryRank): rank 0 runs it and calls the others into
/// its decimation; they wait for the call, each in its own work directory, or for rank 0 to
/// say the input needs none. A failure of rank 0 in the shared decimation, like any failure
/// of another rank, leaves ranks in a collective call: the job stops as a whole.
void run_shared_item(const std::vector<JobItem>& all, std::size_t index, const std::filesystem::path& job_file,
                     const Config& config, const std::filesystem::path& html, bool force, Progress* progress,
                     const std::map<std::string, RunItemRecord>& earlier, detail::RankPart& part) {
  const JobItem& item = all[index];
  const std::size_t items = all.size();
  dist::set_shared_job(true);
  if (part.figures.rank == 0) {
    RunItemRecord row = run_item(item, items, job_file, config, html, force, progress, earlier);
    dist::release_waiting_ranks();  // when it was skipped, failed or not decimated
    if (dist::out_of_step()) throw std::runtime_error(item.input.string() + ": " + row.error);
    part.figures.items += 1;
    part.figures.points += row.points;
    part.rows.emplace_back(index, std::move(row));
  } else {
    Config item_config = config;
    item_config.run.workdir = item_work_directory(item, config, job_file.parent_path(), items).string();
    serve_shared_job(item.input, item.output, item_config);
  }
  dist::set_shared_job(false);
}

}  // namespace

int run_job(const std::filesystem::path& job_file, const Config& config, bool force, Progress* progress) {
  const std::vector<JobItem> items = checked_job_items(job_file, config);
  const std::filesystem::path html = html_report_path(job_file, config, items);
  const dist::Ranks ranks = dist::ranks();
  const std::uint64_t shared_above = decimation_target(config);
  const std::vector<int> owners = detail::item_ranks(items, ranks.size, shared_above);
  const auto shared = static_cast<std::size_t>(std::count(owners.begin(), owners.end(), detail::kEveryRank));
  if (ranks.size > 1 && ranks.rank == 0) {
    spdlog::info("{} inputs over {} ranks (each input on one rank, the biggest first)", items.size() - shared,
                 ranks.size);
    if (shared > 0)
      spdlog::info("{} inputs of more than about {} points shared by all ranks first, one after another (rank 0 runs "
                   "each, all ranks decimate it)",
                   shared, shared_above);
  }
  const std::map<std::string, RunItemRecord> earlier = earlier_items(html);
  detail::RankPart part;
  part.figures.rank = ranks.rank;
  part.figures.host = dist::host_name();
  const auto start = std::chrono::steady_clock::now();
  try {
    for (std::size_t i = 0; i < items.size(); ++i) {  // the shared ones first: every rank is free for them
      if (owners[i] != detail::kEveryRank) continue;
      run_shared_item(items, i, job_file, config, html, force, progress, earlier, part);
    }
    for (std::size_t i = 0; i < items.size(); ++i) {
      if (owners[i] != ranks.rank) continue;
      RunItemRecord row = run_item(items[i], items.size(), job_file, config, html, force, progress, earlier);
      row.rank = ranks.rank;
      part.figures.items += 1;
      part.figures.points += row.points;
      part.rows.emplace_back(i, std::move(row));
    }
  } catch (const std::exception& e) {
    // Not an input's failure (those are its row's): this rank cannot meet the others in the
    // collective calls below, so it stops every rank rather than leave them waiting.
    if (ranks.size == 1) throw;
    spdlog::error("{}: stopping every rank of the job", e.what());
    dist::abort_job(1);
  }
  part.figures.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  part.figures.peak_rss_bytes = static_cast<double>(peak_rss_bytes());
  // The collective calls, the sum first: what rank 0 does with the rows may throw.
  const auto failed_here = std::count_if(part.rows.begin(), part.rows.end(), [](const auto& r) { return failed(r.second); });
  const int failed_items = static_cast<int>(dist::sum_over_ranks(failed_here));
  auto [rows, rank_figures] = detail::gather_parts(part);
  if (ranks.rank != 0) return failed_items;
  if (ranks.size == 1) rank_figures.clear();
  const bool any_reused = std::any_of(rows.begin(), rows.end(), [](const RunItemRecord& r) { return !r.stages_reused.empty(); });
  if (rows.size() > 1 || failed_items || any_reused) log_summary(rows, ranks.size > 1);
  if (!rank_figures.empty()) log_ranks(rank_figures);
  if (!html.empty()) write_run_reports(html, job_file, config, std::move(rows), std::move(rank_figures));
  return failed_items;
}

}  // namespace crust
