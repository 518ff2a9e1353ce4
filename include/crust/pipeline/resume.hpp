// Resuming a run after a crash (SIGKILL, OOM killer, power): each checkpointed step of the
// run marks its result in the work directory complete with a small manifest
// (`stages/<step>.json`): the step, a key (a hash chained over the input file's size and
// mtime and the configuration values each step so far depends on), the input file's identity
// (size, mtime, the checksum of its whole contents), the files of the result with their sizes and
// checksums, the stage records of the step and the step's own state. A run with
// run.resume takes every step whose manifest matches from the work directory instead of
// running it, up to the first that does not (logged with the reason); from there on, the
// later manifests and every file no kept manifest names are removed and the steps run.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "crust/pipeline/config.hpp"
#include "crust/pipeline/report.hpp"

namespace crust {

/// A file whose size and checksum (util/checksum.hpp) its writer knows from the bytes it
/// wrote (a checkpoint need not read it back).
struct KnownFile {
  std::string name;  // relative to the work directory
  std::uint64_t size = 0, checksum = 0;
};

class ResumeState {
 public:
  /// The manifests of `workdir` for a run of `input`; with `resume` false none is reused
  /// (they are still written, for a later resume). `input_checksum` gives the checksum of the
  /// input's whole contents (PointStream::content_checksum: the grid pass's, which reads it
  /// anyway): part of the input's identity in every manifest, asked for when the first
  /// manifest is read or written.
  ResumeState(std::filesystem::path workdir, const std::filesystem::path& input, bool resume,
              std::function<std::uint64_t()> input_checksum);
  ~ResumeState();
  ResumeState(const ResumeState&) = delete;
  ResumeState& operator=(const ResumeState&) = delete;

  /// The key of `step` chained after the previous step's, from the configuration values it
  /// depends on (config_values).
  std::string key(const std::string& step, const std::string& config_values);
  /// The manifest's state of `step` when it can be reused: its key matches, and every file it
  /// names is there with its size and checksum; its stage records go into `report` (marked
  /// reused). Otherwise nullopt, a log line saying why, and from here on nothing is reused.
  std::optional<nlohmann::json> reuse(const std::string& step, const std::string& key, Report& report);
  /// Records `step` complete: its result `files` (relative to the work directory), the stage
  /// records the report got from `first_record` on, and its `state`. Files are synced first.
  void complete(const std::string& step, const std::string& key, const std::vector<std::string>& files,
                const Report& report, std::size_t first_record, const nlohmann::json& state);

  /// A long step's progress (a decimation level): records that the step whose key was made
  /// last has its partial result in `files` with `state` (`stages/<step>.partial.json`,
  /// replaced by each later checkpoint and removed when the step is complete). Files in
  /// `appended` only grow between checkpoints: each is recorded by a chain of checksums of
  /// what was appended since the last checkpoint, and a resumed run takes the prefix recorded
  /// (a killed run may have appended more).
  /// Files in `known` are recorded with the size and checksum given.
  void checkpoint(const std::vector<std::string>& files, const nlohmann::json& state,
                  const std::vector<std::string>& appended = {}, const std::vector<KnownFile>& known = {});
  /// The state of the last checkpoint of the step whose key was made last, when its key
  /// matches and its files are there unchanged (reuse() keeps them then, instead of
  /// discarding them with the rest): the step continues from it.
  std::optional<nlohmann::json> partial() const;

 private:
  void discard_from_here();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The values of the configuration keys whose names start with one of `prefixes`, one
/// "name = value" line each, in declaration order (a step's key hashes them).
std::string config_values(const Config& config, const std::vector<std::string>& prefixes);

}  // namespace crust
