#include "crust/util/atomic_file.hpp"

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <system_error>
#include <unistd.h>

#include "crust/util/checksum.hpp"
#include "crust/util/error.hpp"
#include "crust/util/interrupt.hpp"
#include "crust/util/memory.hpp"
#include "crust/util/safe_directory.hpp"

namespace crust {

namespace {

std::atomic<unsigned> temp_counter{0};

/// `.<name>.tmp-`, or for a name too long to take it and a pid and counter within a file
/// name's 255 bytes, `.<checksum of the name>.tmp-`.
std::string temp_prefix(const std::filesystem::path& target) {
  const std::string name = target.filename().string();
  constexpr std::size_t kNameMax = 255, kTail = 6 + 10 + 1 + 10;  // ".tmp-" pid "-" counter
  if (name.size() + kTail <= kNameMax) return "." + name + ".tmp-";
  return ".crust-" + checksum_hex(bytes_checksum(name)) + ".tmp-";
}

/// Temporaries `.<name>.tmp-<pid>-<n>` of processes that no longer exist.
void remove_stale_temporaries(const std::filesystem::path& target) {
  const std::string prefix = temp_prefix(target);
  const std::filesystem::path dir = target.parent_path().empty() ? "." : target.parent_path();
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    struct stat st {};
    if (::lstat(entry.path().c_str(), &st) != 0 || st.st_uid != ::geteuid()) continue;  // only our own
    const long pid = std::strtol(name.c_str() + prefix.size(), nullptr, 10);
    if (pid > 0 && pid != ::getpid() && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH)
      std::filesystem::remove_all(entry.path(), ec);
  }
}

/// A new temporary's path beside `target`: `.<name>.tmp-<pid>-<n>`.
std::filesystem::path fresh_temporary(const std::filesystem::path& target) {
  return target.parent_path() /
         (temp_prefix(target) + std::to_string(::getpid()) + "-" + std::to_string(temp_counter.fetch_add(1)));
}

}  // namespace

AtomicOutput::AtomicOutput(std::filesystem::path target) : target_(std::move(target)) {
  std::error_code ec;
  if (std::filesystem::is_directory(target_, ec))
    throw resource_error(target_.string() + ": the output path is a directory");
  check_shared_directory(target_.parent_path(), target_);
  remove_stale_temporaries(target_);
  temp_ = fresh_temporary(target_);
  slot_ = register_cleanup(temp_, Cleanup::file);
  const int fd = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
  if (fd < 0) {
    const std::string why = std::strerror(errno);
    release_cleanup(slot_);
    throw resource_error(target_.string() + ": cannot write the output here (" + why + ")");
  }
  ::close(fd);
}

AtomicOutput::~AtomicOutput() {
  if (!committed_) {
    std::error_code ec;
    std::filesystem::remove_all(temp_, ec);
  }
  release_cleanup(slot_);
}

void AtomicOutput::become_directory(std::filesystem::path target) {
  std::error_code ec;
  std::filesystem::remove(temp_, ec);
  release_cleanup(slot_);
  check_tileset_target(target);  // before its encoding: a directory crust did not write stays
  target_ = std::move(target);
  directory_ = true;
  remove_stale_temporaries(target_);
  temp_ = fresh_temporary(target_);
  slot_ = register_cleanup(temp_, Cleanup::tree);
  if (::mkdir(temp_.c_str(), 0777) != 0)  // exclusively: never one that someone else put there
    throw resource_error(target_.string() + ": cannot write the output here (" + std::strerror(errno) + ")");
}

void AtomicOutput::commit() {
  if (committed_) return;
  std::error_code ec;
  std::filesystem::path old;  // an earlier tileset of crust's, moved aside, then removed file by file
  if (directory_ && std::filesystem::symlink_status(target_, ec).type() != std::filesystem::file_type::not_found) {
    check_tileset_target(target_);
    old = fresh_temporary(target_);
    std::filesystem::rename(target_, old, ec);
    if (ec)
      throw resource_error(target_.string() + ": cannot move the earlier tileset aside (" + ec.message() + ")");
  }
  std::filesystem::rename(temp_, target_, ec);
  if (ec) {
    std::error_code back;
    if (!old.empty()) std::filesystem::rename(old, target_, back);
    throw resource_error(target_.string() + ": cannot move the finished output into place (" +
                         ec.message() + ")");
  }
  committed_ = true;
  release_cleanup(slot_);
  slot_ = -1;
  if (!old.empty()) remove_crust_tileset(old);
}

namespace {

bool is_tile_name(const std::string& name) {
  const std::size_t dot = name.find('.');
  if (dot == 0 || dot == std::string::npos) return false;
  for (std::size_t i = 0; i < dot; ++i)
    if (name[i] < '0' || name[i] > '9') return false;
  const std::string ext = name.substr(dot);
  return ext == ".glb" || ext == ".drc";
}

/// Whether tileset.json names crust as its generator ("generator": "crust", as it writes it).
bool written_by_crust(const std::filesystem::path& tileset_json) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(std::filesystem::symlink_status(tileset_json, ec))) return false;
  std::ifstream in(tileset_json, std::ios::binary);
  std::string head(4096, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  std::string compact;
  for (const char c : head)
    if (c != ' ' && c != '\n' && c != '\t' && c != '\r') compact += c;
  return compact.find("\"generator\":\"crust\"") != std::string::npos;
}

}  // namespace

std::filesystem::path foreign_tileset_entry(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::symlink_status(dir, ec).type() != fs::file_type::directory) return dir;
  if (!written_by_crust(dir / "tileset.json")) return dir / "tileset.json";
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name == "tileset.json") continue;
    if (name != "tiles" || entry.symlink_status(ec).type() != fs::file_type::directory) return entry.path();
    for (const auto& tile : fs::directory_iterator(entry.path(), ec))
      if (!is_tile_name(tile.path().filename().string()) || !tile.is_regular_file(ec) || tile.is_symlink(ec))
        return tile.path();
  }
  return ec ? dir : fs::path();
}

void check_tileset_target(const std::filesystem::path& dir) {
  std::error_code ec;
  if (std::filesystem::symlink_status(dir, ec).type() == std::filesystem::file_type::not_found) return;
  const std::filesystem::path foreign = foreign_tileset_entry(dir);
  if (foreign.empty()) return;
  const std::string what = foreign == dir ? "it is not a directory crust can replace"
                           : foreign == dir / "tileset.json" ? "its tileset.json was not written by crust"
                                                             : "it holds " + foreign.string() + ", which crust did not write";
  throw resource_error(dir.string() + ": the tileset's directory is in the way (" + what +
                       "); crust replaces only a tileset of its own: move it, or write the output elsewhere");
}

void remove_crust_tileset(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  for (const auto& tile : fs::directory_iterator(dir / "tiles", ec))
    if (is_tile_name(tile.path().filename().string())) fs::remove(tile.path(), ec);
  fs::remove(dir / "tiles", ec);  // only when empty
  fs::remove(dir / "tileset.json", ec);
  fs::remove(dir, ec);
}

AtomicOutput& OutputSet::add(const std::filesystem::path& target) {
  outputs_.push_back(std::make_unique<AtomicOutput>(target));
  return *outputs_.back();
}

void OutputSet::commit(int exit_status) {
  const InterruptGuard guard;
  for (const auto& output : outputs_) output->commit();
  if (exit_status >= 0) set_interrupt_exit_status(exit_status);
}

void sync_to_disk(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

void write_bytes(const std::filesystem::path& temp, std::string_view bytes, const std::filesystem::path& target,
                 const std::string& what) {
  std::ofstream out(temp, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.flush();
  if (!out) throw resource_error(target.string() + ": cannot write the " + what + " (" + std::strerror(errno) + ")");
}

void write_file_atomically(const std::filesystem::path& target, std::string_view bytes, const std::string& what,
                           bool durable) {
  AtomicOutput output(target);
  write_bytes(output.temp_path(), bytes, target, what);
  if (durable) sync_to_disk(output.temp_path());
  output.commit();
  if (durable) sync_to_disk(target.parent_path().empty() ? "." : target.parent_path());
}

std::string read_file_bytes(const std::filesystem::path& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw input_error(path.string(), "cannot open the " + what);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  if (in.bad()) throw input_error(path.string(), "cannot read the " + what);
  return bytes.str();
}

void check_free_space(const std::filesystem::path& dir, std::uint64_t bytes, const std::string& what) {
  struct statvfs fs {};
  const std::filesystem::path where = dir.empty() ? "." : dir;
  if (::statvfs(where.c_str(), &fs) != 0) return;  // unknown: the write itself will tell
  const auto free = static_cast<std::uint64_t>(fs.f_bavail) * fs.f_frsize;
  if (free < bytes)
    throw resource_error(where.string() + ": not enough free space for " + what + " (about " +
                         format_byte_size(bytes) + " needed, " + format_byte_size(free) + " free)");
}

}  // namespace crust
