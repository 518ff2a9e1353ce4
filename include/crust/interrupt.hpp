// Clean stops on Ctrl-C / SIGTERM: temporaries of unfinished outputs are removed and the
// process exits with 128 + signal, leaving no half-written result.
#pragma once

namespace crust {

/// Installs the SIGINT/SIGTERM handlers (once; the CLI calls it at start).
void install_interrupt_handlers();

/// While registered, `path` is unlinked if the process is interrupted (with `directory`:
/// removed with rmdir after all files, so it goes when it is empty by then). Returns a slot
/// to release, or -1 when every slot is taken (then the path is simply not cleaned).
int register_temporary(const char* path, bool directory = false);
void release_temporary(int slot);

}  // namespace crust
