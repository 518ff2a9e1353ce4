// The manifests of resumable steps (resume.hpp).
#include "crust/pipeline/resume.hpp"

#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sys/stat.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "crust/pipeline/work_directory.hpp"
#include "crust/util/atomic_file.hpp"
#include "crust/util/checksum.hpp"
#include "crust/util/error.hpp"

namespace crust {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

constexpr int kManifestVersion = 3;  // 2: the input's identity holds the checksum of its whole contents; 3: grid records of double positions
constexpr const char* kManifestDir = "stages";


/// The input file as the key chain knows it: size and modification time (its contents'
/// checksum is added when first needed: Impl::identity).
Json input_identity(const fs::path& input) {
  struct stat st{};
  if (::stat(input.c_str(), &st) != 0) return Json{{"path", input.string()}};
  const auto mtime_ns = static_cast<long long>(st.st_mtim.tv_sec) * 1000000000LL + st.st_mtim.tv_nsec;
  return Json{{"size", static_cast<long long>(st.st_size)}, {"mtime_ns", mtime_ns}};
}

Json record_json(const StageRecord& r) {
  Json counts = Json::object();
  for (const auto& [k, v] : r.counts) counts[k] = v;
  return Json{{"name", r.name}, {"seconds", r.seconds}, {"counts", counts}};
}

/// A chain of range checksums over an append-only file: each checkpoint checksums only what
/// was appended since the one before (at 100M points the decimation's merge graph and nodes
/// grow to 5.6 GB over 13 iterations: whole-file checksums would read 60 GB).
struct AppendLog {
  std::vector<std::uint64_t> sizes;  // the file's size at each checkpoint
  std::uint64_t chain = 0;
  void extend(const fs::path& path, std::uint64_t size) {
    const std::uint64_t from = sizes.empty() ? 0 : sizes.back();
    Checksum c;
    c.mix(chain);
    c.mix(range_checksum(path, from, size));
    c.mix(size);
    chain = c.h;
    sizes.push_back(size);
  }
};

/// The chain of `sizes` recomputed from the file, or nullopt when it is shorter than the last.
std::optional<std::uint64_t> chain_of(const fs::path& path, const std::vector<std::uint64_t>& sizes) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec || (!sizes.empty() && size < sizes.back())) return std::nullopt;
  AppendLog log;
  for (const std::uint64_t s : sizes) log.extend(path, s);
  return log.chain;
}

}  // namespace

struct ResumeState::Impl {
  fs::path workdir;
  Json input;
  bool reusing = false;   // still taking steps from the work directory
  std::string previous;   // the key of the last step
  std::string step;       // the last step whose key was made
  std::optional<Json> partial;  // its checkpoint's state, when it can continue from there
  std::map<std::string, AppendLog> appended;  // the checkpointed step's append-only files
  std::set<std::string> kept_files;      // named by the manifests reused so far
  std::set<std::string> kept_manifests;  // their file names in stages/
  std::function<std::uint64_t()> contents;  // the input's checksum (the grid pass's, or read when asked)
  /// The input's identity with the checksum of its whole contents.
  const Json& identity() {
    if (!input.contains("contents")) input["contents"] = checksum_hex(contents());
    return input;
  }
  fs::path manifest(const std::string& step) const { return workdir / kManifestDir / (step + ".json"); }
  fs::path partial_manifest(const std::string& step) const { return workdir / kManifestDir / (step + ".partial.json"); }
  /// Why the files of manifest `m` cannot be taken, or empty when they can.
  std::string files_differ(const Json& m) const;
};

std::string ResumeState::Impl::files_differ(const Json& m) const {
  for (const Json& f : m.value("appended", Json::array())) {  // a prefix of each, as recorded
    const std::string name = f["name"].get<std::string>();
    const std::optional<std::uint64_t> chain = chain_of(workdir / name, f["sizes"].get<std::vector<std::uint64_t>>());
    if (!chain) return name + " is missing or shorter than at the checkpoint";
    if (checksum_hex(*chain) != f["chain"].get<std::string>()) return name + " has other contents";
  }
  for (const Json& f : m["files"]) {
    const std::string name = f["name"].get<std::string>();
    std::error_code ec;
    const auto size = fs::file_size(workdir / name, ec);
    if (ec) return name + " is missing";
    if (size != f["size"].get<std::uint64_t>()) return name + " has another size";
    if (checksum_hex(file_checksum(workdir / name)) != f["checksum"].get<std::string>()) return name + " has other contents";
  }
  return {};
}

namespace {

std::optional<Json> read_manifest(const fs::path& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  try {
    return Json::parse(in);
  } catch (const Json::exception&) {
    return std::nullopt;
  }
}

}  // namespace

ResumeState::ResumeState(fs::path workdir, const fs::path& input, bool resume,
                         std::function<std::uint64_t()> input_checksum)
    : impl_(std::make_unique<Impl>()) {
  impl_->workdir = std::move(workdir);
  impl_->input = input_identity(input);
  impl_->contents = std::move(input_checksum);
  impl_->reusing = resume;
  impl_->previous = checksum_hex(bytes_checksum("crust " + std::to_string(kManifestVersion) + " " + impl_->input.dump()));
  std::error_code ec;
  fs::create_directories(impl_->workdir / kManifestDir, ec);
  if (ec) throw resource_error((impl_->workdir / kManifestDir).string() + ": cannot create it (" + ec.message() + ")");
  // A fresh work directory: nothing to resume, and nothing to say about it.
  if (fs::is_empty(impl_->workdir / kManifestDir, ec)) impl_->reusing = false;
}

ResumeState::~ResumeState() = default;

std::string ResumeState::key(const std::string& step, const std::string& config_values) {
  impl_->previous = checksum_hex(bytes_checksum(impl_->previous + "\n" + step + "\n" + config_values));
  impl_->step = step;
  impl_->partial.reset();
  impl_->appended.clear();
  return impl_->previous;
}

std::optional<nlohmann::json> ResumeState::reuse(const std::string& step, const std::string& key, Report& report) {
  if (!impl_->reusing) return std::nullopt;
  const fs::path path = impl_->manifest(step);
  const auto stop = [&](const std::string& why) -> std::optional<nlohmann::json> {
    // A checkpoint of the step's progress with the same key: its files stay, the step goes on from it.
    const std::optional<Json> p = read_manifest(impl_->partial_manifest(step));
    if (p && p->value("key", std::string()) == key && p->value("input", Json()) == impl_->identity() &&
        p->contains("files") && impl_->files_differ(*p).empty()) {
      for (const Json& f : (*p)["files"]) impl_->kept_files.insert(f["name"].get<std::string>());
      for (const Json& f : p->value("appended", Json::array())) {
        impl_->kept_files.insert(f["name"].get<std::string>());
        impl_->appended[f["name"].get<std::string>()] = {f["sizes"].get<std::vector<std::uint64_t>>(),
                                                         std::stoull(f["chain"].get<std::string>(), nullptr, 16)};
      }
      impl_->kept_manifests.insert(impl_->partial_manifest(step).filename().string());
      impl_->partial = (*p)["state"];
      spdlog::info("resume: step {} continues from its checkpoint ({})", step, why);
    } else if (p) {
      spdlog::info("resume: step {} runs again: {}; its checkpoint cannot be continued ({})", step, why,
                   p->value("key", std::string()) != key ? "the configuration it depends on changed"
                                                          : impl_->files_differ(*p));
    } else {
      spdlog::info("resume: step {} runs again: {}", step, why);
    }
    discard_from_here();
    return std::nullopt;
  };
  std::ifstream in(path);
  if (!in) return stop("no manifest (the run ended before it was complete)");
  Json m;
  try {
    m = Json::parse(in);
  } catch (const Json::exception&) {
    return stop(path.string() + " is not valid JSON");
  }
  if (m.value("input", Json()) != impl_->identity()) return stop("the input file changed");
  if (m.value("key", std::string()) != key) return stop("the configuration it depends on changed");
  if (const std::string why = impl_->files_differ(m); !why.empty()) return stop(why);
  for (const Json& f : m["files"]) impl_->kept_files.insert(f["name"].get<std::string>());
  impl_->kept_manifests.insert(path.filename().string());
  for (const Json& r : m["records"]) {
    StageRecord record;
    record.name = r["name"].get<std::string>();
    record.start = std::chrono::duration<double>(std::chrono::steady_clock::now() - report.started).count();
    record.reused = true;
    record.counts.emplace_back("reused_seconds", r["seconds"].get<double>());
    for (const auto& [k, v] : r["counts"].items()) record.counts.emplace_back(k, v.get<double>());
    report.stages.push_back(std::move(record));
  }
  spdlog::info("resume: step {} taken from {}", step, impl_->workdir.string());
  return nlohmann::json(m["state"]);
}

void ResumeState::complete(const std::string& step, const std::string& key, const std::vector<std::string>& files,
                           const Report& report, std::size_t first_record, const nlohmann::json& state) {
  impl_->reusing = false;  // a step ran: the later ones depend on it
  Json m{{"version", kManifestVersion}, {"step", step}, {"key", key}, {"input", impl_->identity()},
         {"files", Json::array()}, {"records", Json::array()}, {"state", Json(state)}};
  for (const std::string& name : files) {
    const fs::path file = impl_->workdir / name;
    sync_to_disk(file);
    m["files"].push_back({{"name", name}, {"size", fs::file_size(file)}, {"checksum", checksum_hex(file_checksum(file))}});
  }
  for (std::size_t i = first_record; i < report.stages.size(); ++i) m["records"].push_back(record_json(report.stages[i]));
  write_file_atomically(impl_->manifest(step), m.dump(1) + "\n", "step's manifest", true);  std::error_code ec;
  fs::remove(impl_->partial_manifest(step), ec);  // complete: its progress is history
}

void ResumeState::checkpoint(const std::vector<std::string>& files, const nlohmann::json& state,
                             const std::vector<std::string>& appended, const std::vector<KnownFile>& known) {
  Json m{{"version", kManifestVersion}, {"step", impl_->step}, {"key", impl_->previous}, {"input", impl_->identity()},
         {"files", Json::array()}, {"appended", Json::array()}, {"state", Json(state)}};
  for (const std::string& name : appended) {
    const fs::path file = impl_->workdir / name;
    AppendLog& log = impl_->appended[name];
    const std::uint64_t size = fs::file_size(file);
    if (!log.sizes.empty() && size < log.sizes.back()) log = {};  // cut back: a chain of its own
    log.extend(file, size);
    m["appended"].push_back({{"name", name}, {"sizes", log.sizes}, {"chain", checksum_hex(log.chain)}});
  }
  // The files are not synced (a step's result is): a SIGKILL or the OOM killer leaves the page
  // cache intact, and after a power cut a checkpoint whose files were lost fails its checksums
  // and the step starts over. Syncing every level cost the 10M decimation 40% (16.5 -> 23.1 s).
  for (const std::string& name : files) {
    const fs::path file = impl_->workdir / name;
    m["files"].push_back({{"name", name}, {"size", fs::file_size(file)}, {"checksum", checksum_hex(file_checksum(file))}});
  }
  for (const KnownFile& f : known) m["files"].push_back({{"name", f.name}, {"size", f.size}, {"checksum", checksum_hex(f.checksum)}});
  write_file_atomically(impl_->partial_manifest(impl_->step), m.dump(1) + "\n", "step's checkpoint", true);
}

std::optional<nlohmann::json> ResumeState::partial() const {
  if (!impl_->partial) return std::nullopt;
  return nlohmann::json(*impl_->partial);
}

/// From the first step that is not reused on: the later manifests go, and every file that
/// no reused manifest names (what a killed step left half written).
void ResumeState::discard_from_here() {
  impl_->reusing = false;
  std::error_code ec;
  std::vector<fs::path> doomed;
  for (const auto& entry : fs::directory_iterator(impl_->workdir / kManifestDir, ec))
    if (!impl_->kept_manifests.contains(entry.path().filename().string())) doomed.push_back(entry.path());
  for (auto it = fs::recursive_directory_iterator(impl_->workdir, ec); !ec && it != fs::end(it); it.increment(ec)) {
    const fs::path rel = fs::relative(it->path(), impl_->workdir);
    if (rel == kWorkLockFile || *rel.begin() == kManifestDir) {
      if (it->is_directory()) it.disable_recursion_pending();
      continue;
    }
    if (it->is_regular_file() && !impl_->kept_files.contains(rel.string())) doomed.push_back(it->path());
  }
  for (const fs::path& path : doomed) fs::remove(path, ec);
}

}  // namespace crust
