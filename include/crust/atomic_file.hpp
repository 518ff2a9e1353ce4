// Output through a temporary file and an atomic rename: nothing half-written is ever left,
// also when the process is interrupted (the temporary is registered with interrupt.hpp).
#pragma once

#include <filesystem>

namespace crust {

class AtomicOutput {
 public:
  /// Chooses a temporary path in the directory of `target` (same file system).
  explicit AtomicOutput(std::filesystem::path target);
  ~AtomicOutput();  // removes the temporary when commit() was not reached
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;

  const std::filesystem::path& temp_path() const { return temp_; }
  const std::filesystem::path& target() const { return target_; }
  /// Renames the temporary onto the target. Throws crust::Error (resource) on failure.
  void commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path temp_;
  bool committed_ = false;
  int slot_ = -1;  // registration for removal on Ctrl-C (crust/interrupt.hpp)
};

}  // namespace crust
