// Signal-safe removal of registered temporaries: fixed slots, unlink() and _exit() only.
#include "crust/interrupt.hpp"

#include <array>
#include <atomic>
#include <csignal>
#include <cstring>
#include <unistd.h>

namespace crust {
namespace {

constexpr int kSlots = 32;
constexpr std::size_t kPathMax = 4096;
std::array<std::atomic<bool>, kSlots> claimed{};  // the slot belongs to a caller
std::array<std::atomic<bool>, kSlots> armed{};    // and its path is complete
std::array<std::atomic<bool>, kSlots> is_directory{};
std::array<std::array<char, kPathMax>, kSlots> paths{};

extern "C" void on_signal(int sig) {
  for (int i = 0; i < kSlots; ++i)
    if (armed[i].load() && !is_directory[i].load()) ::unlink(paths[i].data());
  for (int i = kSlots - 1; i >= 0; --i)  // inner directories were registered later
    if (armed[i].load() && is_directory[i].load()) ::rmdir(paths[i].data());
  ::_exit(128 + sig);
}

}  // namespace

void install_interrupt_handlers() {
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  ::sigaction(SIGINT, &action, nullptr);
  ::sigaction(SIGTERM, &action, nullptr);
}

int register_temporary(const char* path, bool directory) {
  if (std::strlen(path) >= kPathMax) return -1;
  for (int i = 0; i < kSlots; ++i) {
    bool expected = false;
    if (!claimed[i].compare_exchange_strong(expected, true)) continue;
    std::strcpy(paths[i].data(), path);
    is_directory[i] = directory;
    armed[i] = true;
    return i;
  }
  return -1;
}

void release_temporary(int slot) {
  if (slot < 0) return;
  armed[slot] = false;
  claimed[slot] = false;
}

}  // namespace crust
