// Clean stops on Ctrl-C, SIGTERM and SIGHUP: everything a run registered for cleanup (the
// temporaries of unfinished outputs, the work directory with every file its stages made) is
// removed and the process exits with 128 + signal, leaving no half-written result. Once the
// run's outputs are in place, an interrupt exits with the status the run set (0).
//
// The signals are blocked in every thread and taken by one watcher thread (sigwait), so the
// cleanup runs as ordinary code, after any commit of outputs that is in progress.
#pragma once

#include <cstddef>
#include <filesystem>
#include <system_error>

namespace crust {

/// Blocks SIGINT, SIGTERM and SIGHUP in the calling thread and in every thread it creates
/// afterwards, and starts the watcher thread. Call once, at the start of main, before any
/// other thread exists.
void install_interrupt_handlers();

enum class Cleanup {
  file,      // unlink the path
  tree,      // remove the directory and everything in it
  contents,  // remove everything in the directory, keep the directory
};

/// Cleans `path` up as `how` says, now (what an interrupt does to a registered path).
void clean_up(const std::filesystem::path& path, Cleanup how, std::error_code& ec);

/// While registered, `path` is cleaned up as `how` says if the process is interrupted.
/// Returns a slot for release_cleanup().
int register_cleanup(const std::filesystem::path& path, Cleanup how);
void release_cleanup(int slot);

/// Holds interrupts off while it lives (they wait until it is destroyed): for renaming a
/// run's outputs into place together.
class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;
};

/// A memory mapping of `path` (MappedFile's): a SIGBUS at an address in it (a page of a file
/// truncated meanwhile) ends the process like an interrupt, temporaries removed, with exit
/// status 1 and an error naming the file (install_interrupt_handlers installs the handler;
/// it also ignores SIGXFSZ, so that a write beyond a file-size limit fails with EFBIG).
/// Returns a slot for release_mapping(), -1 when none is free.
int register_mapping(const void* data, std::size_t size, const std::filesystem::path& path);
void release_mapping(int slot);

/// The exit status of an interrupt from now on (e.g. 0 once every output is in place);
/// -1 restores the default, 128 + signal. Call it while an InterruptGuard is held.
void set_interrupt_exit_status(int status);

}  // namespace crust
