#include "crust/util/atomic_file.hpp"

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/statvfs.h>
#include <system_error>
#include <unistd.h>

#include "crust/util/error.hpp"
#include "crust/util/interrupt.hpp"
#include "crust/util/memory.hpp"

namespace crust {

namespace {

std::atomic<unsigned> temp_counter{0};

std::string temp_prefix(const std::filesystem::path& target) { return "." + target.filename().string() + ".tmp-"; }

/// Temporaries `.<name>.tmp-<pid>-<n>` of processes that no longer exist.
void remove_stale_temporaries(const std::filesystem::path& target) {
  const std::string prefix = temp_prefix(target);
  const std::filesystem::path dir = target.parent_path().empty() ? "." : target.parent_path();
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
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
  remove_stale_temporaries(target_);
  temp_ = fresh_temporary(target_);
  slot_ = register_cleanup(temp_, Cleanup::file);
  const int fd = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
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
  target_ = std::move(target);
  directory_ = true;
  remove_stale_temporaries(target_);
  temp_ = fresh_temporary(target_);
  slot_ = register_cleanup(temp_, Cleanup::tree);
  if (!std::filesystem::create_directory(temp_, ec) || ec)
    throw resource_error(target_.string() + ": cannot write the output here (" + ec.message() + ")");
}

void AtomicOutput::commit() {
  if (committed_) return;
  std::error_code ec;
  if (directory_ && std::filesystem::is_directory(target_, ec)) {
    if (!std::filesystem::exists(target_ / "tileset.json", ec))
      throw resource_error(target_.string() + ": a directory that is not an earlier tileset is in the way");
    std::filesystem::remove_all(target_, ec);
  }
  std::filesystem::rename(temp_, target_, ec);
  if (ec) {
    throw resource_error(target_.string() + ": cannot move the finished output into place (" +
                         ec.message() + ")");
  }
  committed_ = true;
  release_cleanup(slot_);
  slot_ = -1;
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

void write_file_atomically(const std::filesystem::path& target, std::string_view bytes, const std::string& what,
                           bool durable) {
  AtomicOutput output(target);
  {
    std::ofstream out(output.temp_path(), std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) throw resource_error(target.string() + ": cannot write the " + what + " (" + std::strerror(errno) + ")");
  }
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
