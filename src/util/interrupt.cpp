// The watcher thread of interrupt.hpp: it waits for SIGINT, SIGTERM or SIGHUP, removes what
// is registered (under the same mutex that commits outputs), and exits.
#include "crust/util/interrupt.hpp"

#include <csignal>
#include <cstring>
#include <map>
#include <mutex>
#include <pthread.h>
#include <system_error>
#include <thread>
#include <unistd.h>

namespace crust {
namespace {

namespace fs = std::filesystem;

struct Registered {
  fs::path path;
  Cleanup how;
};

// Recursive: a commit under InterruptGuard releases its temporaries' registrations.
std::recursive_mutex& registry_mutex() {
  static std::recursive_mutex m;
  return m;
}
std::map<int, Registered>& registry() {
  static std::map<int, Registered> r;
  return r;
}
int next_slot = 0;
int exit_status_after_commit = -1;


sigset_t stop_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGHUP);
  return set;
}

[[noreturn]] void stop(int sig) {
  std::unique_lock lock(registry_mutex());  // waits for a commit of outputs in progress
  // Workers go on while we clean: a second pass takes what they created meanwhile.
  for (int pass = 0; pass < 2; ++pass)
    for (auto it = registry().rbegin(); it != registry().rend(); ++it) {
      std::error_code ec;
      clean_up(it->second.path, it->second.how, ec);
    }
  const int status = exit_status_after_commit >= 0 ? exit_status_after_commit : 128 + sig;
  const char* name = sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "SIGHUP";
  char line[160];
  const int n = std::snprintf(line, sizeof line, "crust: stopped by %s%s\n", name,
                              status == 0 ? " after the outputs were written" : "; temporaries removed");
  if (n > 0 && ::write(STDERR_FILENO, line, static_cast<std::size_t>(n)) < 0) {
  }
  ::_exit(status);
}

}  // namespace

void install_interrupt_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    const sigset_t set = stop_signals();
    ::pthread_sigmask(SIG_BLOCK, &set, nullptr);
    std::thread([set] {
      int sig = 0;
      while (::sigwait(&set, &sig) != 0) {
      }
      stop(sig);
    }).detach();
  });
}

void clean_up(const fs::path& path, Cleanup how, std::error_code& ec) {
  switch (how) {
    case Cleanup::file: fs::remove(path, ec); break;
    case Cleanup::tree: fs::remove_all(path, ec); break;
    case Cleanup::contents:
      for (const auto& entry : fs::directory_iterator(path, ec)) fs::remove_all(entry.path(), ec);
      break;
  }
}

int register_cleanup(const fs::path& path, Cleanup how) {
  const std::lock_guard lock(registry_mutex());
  const int slot = next_slot++;
  registry().emplace(slot, Registered{path, how});
  return slot;
}

void release_cleanup(int slot) {
  if (slot < 0) return;
  const std::lock_guard lock(registry_mutex());
  registry().erase(slot);
}

InterruptGuard::InterruptGuard() { registry_mutex().lock(); }
InterruptGuard::~InterruptGuard() { registry_mutex().unlock(); }

void set_interrupt_exit_status(int status) { exit_status_after_commit = status; }

}  // namespace crust
