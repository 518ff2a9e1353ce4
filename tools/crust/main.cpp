// The crust command line: parse, load the config, run the pipeline, report, exit status.
//   0 success, 1 bad input or failure (one clear error line), 2 wrong usage.
#include <CLI/CLI.hpp>
#include <cctype>
#include <cstdio>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <sched.h>
#include <thread>
#include <unistd.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/spdlog.h>

#include "crust/dist/collectives.hpp"
#include "crust/dist/ranks.hpp"
#include "crust/pipeline/config.hpp"
#include "crust/pipeline/stages.hpp"
#include "crust/util/error.hpp"
#include "crust/util/interrupt.hpp"
#include "crust/mesh/inspect.hpp"
#include "crust/pipeline/inspect_file.hpp"
#include "crust/util/memory.hpp"
#include "crust/pipeline/html_report.hpp"
#include "crust/pipeline/job.hpp"
#include "crust/io/tileset.hpp"
#include "crust/io/mesh_io.hpp"
#include "crust/pipeline/path_checks.hpp"
#include "crust/pipeline/pipeline.hpp"
#include "crust/io/point_io.hpp"
#include "progress_display.hpp"

namespace {

struct ReconstructArgs {
  std::string input, output, config_file, report, html, workdir;
  std::vector<std::string> overrides;
  int threads = -1;
  bool keep_workdir = false;
  bool no_inspect = false;
  bool resume = false;   // reconstruct --resume
  bool restart = false;  // run --restart
};

/// The configuration of a command: a job resumes by default (its file may say otherwise,
/// --restart always does).
crust::Config load_config(const ReconstructArgs& a, bool resume_by_default = false) {
  crust::Config config;
  config.run.resume = resume_by_default;
  if (!a.config_file.empty()) crust::load_config_file(a.config_file, config);
  for (const auto& s : a.overrides) crust::apply_override(s, config);
  if (a.threads >= 0) config.run.threads = a.threads;
  if (!a.workdir.empty()) config.run.workdir = std::filesystem::absolute(a.workdir).string();
  if (a.keep_workdir) config.run.keep_workdir = true;
  if (a.resume) config.run.resume = true;
  if (a.restart) config.run.resume = false;
  return config;
}

/// Before any work: reconstruct writes neither onto what it reads nor into its work directory.
void check_reconstruct_paths(const ReconstructArgs& a, const crust::Config& config, const std::string& log_file) {
  crust::RunPaths paths;
  paths.reads = {{"input", a.input}, {"config", a.config_file}};
  paths.writes = {{"output", a.output}, {"report", a.report}, {"HTML report", a.html}, {"log", log_file}};
  paths.work_directories = {crust::work_directory_for(a.output, config)};
  paths.replaced_directories = {crust::tileset_directory(a.output)};  // a .drc output's, should it be tiled
  crust::check_run_paths(paths);
}

int run_reconstruct(const ReconstructArgs& a, const crust::Config& config, crust::Progress& progress) {
  crust::Report report;
  report.progress = &progress;
  const bool inspect = (!a.report.empty() || !a.html.empty()) && !a.no_inspect;
  crust::reconstruct_file(a.input, a.output, config, report, inspect, a.report, a.html);
  spdlog::info("wrote {} ({} vertices, {} triangles)\n{}", a.output, report.count("write", "vertices"),
               report.count("write", "triangles"), report.stage_table());
  if (!a.html.empty()) spdlog::info("report: {}", a.html);
  return 0;
}

int run_report(const std::string& path, const std::string& out) {
  const std::filesystem::path html = crust::regenerate_html_report(path, out);
  spdlog::info("report: {}", html.string());
  return 0;
}

struct InspectArgs {
  std::string mesh, reference, points, budget;
  bool json = false, streamed = false;
  std::size_t samples = crust::InspectOptions{}.samples;
  unsigned seed = 0;
};

/// After printing to stdout: 0, or an error when it could not be written (`> /dev/full`).
int checked_stdout() {
  std::cout.flush();
  if (!std::cout) throw crust::resource_error("cannot write to standard output (" + std::string(std::strerror(errno)) + ")");
  return 0;
}

int run_inspect(const InspectArgs& a) {
  crust::InspectFileOptions options;
  options.reference = a.reference;
  options.points = a.points;
  options.samples = a.samples;
  options.seed = a.seed;
  if (!a.budget.empty()) {
    const std::optional<std::uint64_t> bytes = crust::parse_byte_size(a.budget);
    if (!bytes) throw crust::Error(crust::Error::Kind::usage, "--memory-budget: not a size: " + a.budget);
    options.memory_budget = *bytes;
  }
  if (a.streamed) options.mode = crust::InspectFileOptions::Mode::streamed;
  const crust::Inspection inspection = crust::inspect_file(a.mesh, options);
  std::cout << (a.json ? crust::inspection_json(inspection) : crust::inspection_text(inspection));
  return checked_stdout();
}

// Big arrays (CGAL's cells, ours) are touched once each; with 4 KiB pages the page faults
// cost a quarter of the run here. glibc backs malloc with transparent huge pages when its
// tunable is set, which only works from process start: re-execute once with it set.
void ensure_huge_pages(char** argv) {
  if (std::getenv("CRUST_NO_HUGEPAGES") || std::getenv("GLIBC_TUNABLES")) return;
  ::setenv("GLIBC_TUNABLES", "glibc.malloc.hugetlb=1", 1);
  ::execv("/proc/self/exe", argv);  // returns only on failure: then go on without
  ::unsetenv("GLIBC_TUNABLES");
}

/// mpirun binds each of 2 ranks or fewer to one core by default: the rank's threads then share
/// it (measured: rank 0's replay and write 1.6x slower on 2 ranks than on 4). Says so.
void warn_if_bound(int ranks) {
  cpu_set_t set;
  if (::sched_getaffinity(0, sizeof set, &set) != 0) return;
  const int cpus = CPU_COUNT(&set);
  const auto cores = static_cast<int>(std::thread::hardware_concurrency());
  if (cpus >= cores) return;
  spdlog::warn("rank 0 of {} may run on {} of this node's {} cores (mpirun binds ranks to cores): its threads share "
               "them; for threads per rank start mpirun with --bind-to none, or --map-by slot:PE=T for T threads",
               ranks, cpus, cores);
}

/// After a failure: whether the other ranks may be waiting for this one in a collective call
/// (or, rank 0, about to call them in), so that only stopping the whole job ends them: any
/// rank of a shared job but rank 0 before it called the others in (it releases them).
bool stop_whole_job() {
  return crust::dist::out_of_step() || (crust::dist::shared_job() && crust::dist::ranks().rank != 0);
}

/// Leaves the MPI job however main returns.
struct MpiMembership {
  MpiMembership(int* argc, char*** argv) : ranks(crust::dist::start(argc, argv)) {}
  ~MpiMembership() {
    crust::dist::release_waiting_ranks();  // rank 0 of a shared job that did not call them in
    crust::dist::stop();
  }
  crust::dist::Ranks ranks;
};

}  // namespace

int main(int argc, char** argv) {
  ensure_huge_pages(argv);
  crust::install_interrupt_handlers();  // before MPI starts its threads: they inherit the blocked signals
  const MpiMembership mpi(&argc, &argv);
  const bool many_ranks = mpi.ranks.size > 1;
  const bool terminal = ::isatty(STDERR_FILENO) == 1;
  auto logger = std::make_shared<spdlog::logger>("crust", crust::cli::make_stderr_sink(terminal));
  spdlog::set_default_logger(logger);
  const std::string rank_tag = many_ranks ? fmt::format("[rank {}] ", mpi.ranks.rank) : "";
  spdlog::set_pattern("%H:%M:%S %l " + rank_tag + "%v");
  if (many_ranks) logger->flush_on(spdlog::level::trace);  // whole lines into a log file the ranks share
  if (many_ranks && mpi.ranks.rank == 0) warn_if_bound(mpi.ranks.size);

  CLI::App app{"crust: surface reconstruction from scattered points (CRUST with Varnuska's improvements)"};
  app.require_subcommand(1);
  app.fallthrough();  // -q, -v and --log may also follow the subcommand
  bool verbose = false, quiet = false;
  app.add_flag("-v,--verbose", verbose, "more log output");
  app.add_flag("-q,--quiet", quiet, "only warnings and errors, no progress display");
  std::string log_file;
  app.add_option("--log", log_file, "also append the log to this file (a job's `log` key does the same)");

  ReconstructArgs rec;
  auto* reconstruct = app.add_subcommand("reconstruct", "reconstruct a mesh from a point file");
  reconstruct->add_option("INPUT", rec.input, "point file (.ply .xyz .pts .txt .csv .off .obj .drc)")->required();
  reconstruct->add_option("OUTPUT", rec.output, "mesh file; format from the extension (.ply .off .obj .drc)")->required();
  reconstruct->add_option("-c,--config", rec.config_file, "TOML configuration file");
  reconstruct->add_option("--set", rec.overrides, "override one key: key=value (repeatable)");
  reconstruct->add_option("--report", rec.report, "write a JSON report of the run");
  reconstruct->add_option("--html", rec.html, "write an HTML report of the run (figures and a 3D view of the mesh)");
  reconstruct->add_option("-t,--threads", rec.threads, "worker threads (0 = all)")->check(CLI::Range(0, 1024));
  reconstruct->add_option("--workdir", rec.workdir, "work directory for the grid (default: <output stem>.crust-work beside the output)");
  reconstruct->add_flag("--keep-workdir", rec.keep_workdir, "keep the work directory (removed at the end otherwise)");
  reconstruct->add_flag("--resume", rec.resume,
                        "take the steps a killed run of the same output completed from its work directory");
  reconstruct->add_flag("--no-inspect", rec.no_inspect,
                        "leave crust inspect's figures out of the report (the mesh is then freed before it is encoded)");

  ReconstructArgs job;
  auto* run = app.add_subcommand("run", "run a job file: its inputs, output pattern and parameters");
  run->add_option("JOB", job.config_file, "job file (TOML)")->required();
  run->add_option("--set", job.overrides, "override one key: key=value (repeatable)");
  bool force = false;
  run->add_flag("--force", force, "redo inputs whose output is already newer than the input");
  run->add_option("-t,--threads", job.threads, "worker threads (0 = all)")->check(CLI::Range(0, 1024));
  run->add_option("--workdir", job.workdir, "work directory (one subdirectory per input when there are several)");
  run->add_flag("--keep-workdir", job.keep_workdir, "keep the work directories (removed at the end otherwise)");
  run->add_flag("--restart", job.restart, "start every input over (a job resumes what a killed run completed)");

  ReconstructArgs grid_args;
  std::string workdir;
  std::size_t knn_k = 0;
  auto* grid = app.add_subcommand("grid", "build the disk-backed 3D grid of a point file (to prepare a job, for benchmarks)");
  grid->add_option("INPUT", grid_args.input, "point file")->required();
  grid->add_option("--workdir", workdir, "directory for the grid's files (created if missing)")->required();
  grid->add_option("-c,--config", grid_args.config_file, "TOML configuration file");
  grid->add_option("--set", grid_args.overrides, "override one key: key=value (repeatable)");
  grid->add_option("--report", grid_args.report, "write a JSON report of the run");
  grid->add_option("--knn", knn_k, "then query the K nearest neighbours of every point (a benchmark)")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1000}));

  InspectArgs ins;
  auto* inspect = app.add_subcommand("inspect", "print the topology of a mesh and its distances to a reference");
  inspect->add_option("MESH", ins.mesh, "mesh file (.ply .off .obj .drc) or tileset")->required();
  inspect->add_option("--ref", ins.reference, "reference surface: a mesh (.ply .off .obj with faces) or a point file");
  inspect->add_option("--points", ins.points, "the input points: report the fraction that are mesh vertices");
  inspect->add_flag("--json", ins.json, "print one JSON object instead of text");
  inspect->add_option("--samples", ins.samples, "samples per surface for the distances")
      ->capture_default_str()->check(CLI::Range(std::size_t{1}, std::size_t{1} << 32));
  inspect->add_option("--seed", ins.seed, "seed of the surface sampling")->capture_default_str();
  inspect->add_option("--memory-budget", ins.budget,
                      "memory to stay within (e.g. 2GiB; default: as grid.memory_budget's): a bigger binary PLY or "
                      "tileset is inspected as a stream, with external sorts on disk");
  inspect->add_flag("--streamed", ins.streamed, "inspect as a stream whatever the size (the figures are the same)");

  std::string report_path, report_out;
  auto* report_cmd = app.add_subcommand("report", "write the HTML report of an earlier run from its JSON");
  report_cmd->add_option("RUN", report_path, "a run directory (its crust-run.json) or a JSON report")->required();
  report_cmd->add_option("-o,--output", report_out,
                         "the page (default: report.html beside crust-run.json, REPORT.html beside REPORT.json)");

  auto* config = app.add_subcommand("config", "show configuration keys");
  bool defaults = false;
  config->add_flag("--defaults", defaults, "print every key with its default and description, as TOML");
  bool list_stages = false, stages_json = false;
  std::string stages_config;
  std::vector<std::string> stages_overrides;
  config->add_flag("--stages", list_stages, "print the stages of a run in order (name, group, on/off, what it does)");
  config->add_flag("--json", stages_json, "with --stages: as a JSON array");
  config->add_option("-c,--config", stages_config, "with --stages: whether this configuration switches each on");
  config->add_option("--set", stages_overrides, "with --stages: KEY=VALUE overrides, as for reconstruct");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  spdlog::set_level(quiet ? spdlog::level::warn : (verbose ? spdlog::level::debug : spdlog::level::info));
  // Under mpirun a job's inputs are spread over the ranks; `reconstruct` spreads its
  // decimation over them (rank 0 runs the rest); any other command runs on rank 0.
  if (many_ranks && !*run) {
    if (*reconstruct) crust::dist::set_shared_job(true);
    else if (mpi.ranks.rank != 0) return 0;
  }

  try {
    crust::Config job_config, rec_config;
    if (*run) {
      job_config = load_config(job, true);
      if (log_file.empty() && !job_config.job.log.empty())
        log_file = (std::filesystem::path(job.config_file).parent_path() / job_config.job.log).string();
      else if (!log_file.empty())
        job_config.job.log = std::filesystem::absolute(log_file).string();  // checked with the job's paths
      crust::checked_job_items(job.config_file, job_config);  // before the log is opened
    }
    if (*reconstruct) {
      rec_config = load_config(rec);
      check_reconstruct_paths(rec, rec_config, log_file);
    }
    if (*grid) {
      crust::check_run_paths({{{"input", grid_args.input}, {"config", grid_args.config_file}},
                              {{"report", grid_args.report}, {"log", log_file}},
                              {workdir},
                              {}});
    }
    if (!log_file.empty()) {
      auto file = std::make_shared<spdlog::sinks::basic_file_sink_mt>(log_file);
      file->set_pattern("%Y-%m-%d %H:%M:%S %l " + rank_tag + "%v");
      logger->sinks().push_back(file);
    }
    crust::Progress progress_state;
    const crust::cli::ProgressDisplay progress(progress_state, terminal, !quiet && mpi.ranks.rank == 0 && (*run || *reconstruct || *grid));
    if (*config) {
      if (list_stages) {
        crust::Config c;
        if (!stages_config.empty()) crust::load_config_file(stages_config, c);
        for (const auto& o : stages_overrides) crust::apply_override(o, c);
        std::cout << (stages_json ? crust::stages_as_json(c) : crust::stages_as_text(c));
        return checked_stdout();
      }
      if (!defaults) {
        std::cerr << "crust config: nothing to do (try --defaults or --stages)\n";
        return 2;
      }
      std::cout << crust::defaults_as_toml();
      return checked_stdout();
    }
    if (*inspect) return run_inspect(ins);
    if (*report_cmd) return run_report(report_path, report_out);
    if (*grid) {
      crust::Report report;
      report.progress = &progress_state;
      crust::build_grid_file(grid_args.input, workdir, load_config(grid_args), report, knn_k);
      if (!grid_args.report.empty()) report.write_json(grid_args.report);
      spdlog::info("grid of {} points in {}\n{}", report.count("grid", "points"), workdir, report.stage_table());
      return 0;
    }
    if (*run) return crust::run_job(job.config_file, job_config, force, &progress_state) == 0 ? 0 : 1;
    if (many_ranks && mpi.ranks.rank != 0) return crust::serve_shared_job(rec.input, rec.output, rec_config);
    return run_reconstruct(rec, rec_config, progress_state);
  } catch (const crust::Error& e) {
    spdlog::error("{}", e.what());
    const int status = e.kind() == crust::Error::Kind::usage ? 2 : 1;
    if (stop_whole_job()) crust::dist::abort_job(status);
    return status;
  } catch (const std::exception& e) {
    spdlog::error("unexpected failure: {}", e.what());
    if (stop_whole_job()) crust::dist::abort_job(1);
    return 1;
  }
}
