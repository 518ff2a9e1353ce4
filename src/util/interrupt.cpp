// The watcher thread of interrupt.hpp: it waits for SIGINT, SIGTERM or SIGHUP, removes what
// is registered (under the same mutex that commits outputs), and exits.
#include "crust/util/interrupt.hpp"

#include <atomic>
#include <csignal>
#include <cstdint>
#include <cstdio>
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

// The mapped files (mapped_file.cpp registers them): a SIGBUS in one names it.
constexpr int kMappings = 256;
struct Mapping {
  std::atomic<std::uintptr_t> begin{0}, end{0};
  char path[1024] = {};
};
Mapping mappings[kMappings];
std::atomic<int> bus_mapping{-2};  // the mapping a SIGBUS hit: -2 none, -1 one not registered

void on_bus_error(int, siginfo_t* info, void*) {
  const auto at = reinterpret_cast<std::uintptr_t>(info->si_addr);
  int hit = -1;
  for (int i = 0; i < kMappings; ++i)
    if (at >= mappings[i].begin.load() && at < mappings[i].end.load()) hit = i;
  int none = -2;
  if (bus_mapping.compare_exchange_strong(none, hit)) ::kill(::getpid(), SIGTERM);  // the watcher cleans up
  for (;;) ::pause();  // until the watcher ends the process
}

[[noreturn]] void stop(int sig) {
  std::unique_lock lock(registry_mutex());  // waits for a commit of outputs in progress
  // Workers go on while we clean: a second pass takes what they created meanwhile.
  for (int pass = 0; pass < 2; ++pass)
    for (auto it = registry().rbegin(); it != registry().rend(); ++it) {
      std::error_code ec;
      clean_up(it->second.path, it->second.how, ec);
    }
  const int bus = bus_mapping.load();
  const int status = bus != -2 ? 1 : exit_status_after_commit >= 0 ? exit_status_after_commit : 128 + sig;
  const char* name = sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "SIGHUP";
  char line[1400];
  const int n =
      bus >= 0 ? std::snprintf(line, sizeof line,
                               "crust: error: %s: the file was truncated or replaced while crust read it (a page of "
                               "it vanished); temporaries removed: run again on the finished file\n",
                               mappings[bus].path)
      : bus == -1 ? std::snprintf(line, sizeof line,
                                  "crust: error: a mapped file could not be read or written (SIGBUS: a file truncated "
                                  "meanwhile, or its disk full); temporaries removed\n")
                  : std::snprintf(line, sizeof line, "crust: stopped by %s%s\n", name,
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
    struct sigaction bus {};
    bus.sa_sigaction = on_bus_error;
    bus.sa_flags = SA_SIGINFO;
    sigemptyset(&bus.sa_mask);
    ::sigaction(SIGBUS, &bus, nullptr);
    ::signal(SIGXFSZ, SIG_IGN);  // a file-size limit: the write fails with EFBIG, a clear error
    std::thread([set] {
      int sig = 0;
      while (::sigwait(&set, &sig) != 0) {
      }
      stop(sig);
    }).detach();
  });
}

int register_mapping(const void* data, std::size_t size, const fs::path& path) {
  if (data == nullptr || size == 0) return -1;
  for (int i = 0; i < kMappings; ++i) {
    std::uintptr_t free = 0;
    if (!mappings[i].begin.compare_exchange_strong(free, 1)) continue;  // taken
    std::snprintf(mappings[i].path, sizeof mappings[i].path, "%s", path.c_str());
    mappings[i].end.store(reinterpret_cast<std::uintptr_t>(data) + size);
    mappings[i].begin.store(reinterpret_cast<std::uintptr_t>(data));
    return i;
  }
  return -1;  // more mappings than slots: a SIGBUS there is reported without the name
}

void release_mapping(int slot) {
  if (slot < 0 || slot >= kMappings) return;
  mappings[slot].end.store(0);
  mappings[slot].begin.store(0);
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
