#include "crust/atomic_file.hpp"

#include <atomic>
#include <string>
#include <system_error>

#include <unistd.h>

#include "crust/error.hpp"
#include "crust/interrupt.hpp"

namespace crust {

namespace {

std::atomic<unsigned> temp_counter{0};

}  // namespace

AtomicOutput::AtomicOutput(std::filesystem::path target) : target_(std::move(target)) {
  const std::string name = "." + target_.filename().string() + ".tmp-" +
                           std::to_string(::getpid()) + "-" +
                           std::to_string(temp_counter.fetch_add(1));
  temp_ = target_.parent_path() / name;
  slot_ = register_temporary(temp_.c_str());
}

AtomicOutput::~AtomicOutput() {
  if (!committed_) {
    std::error_code ec;
    std::filesystem::remove(temp_, ec);  // nothing to do when it was never created
  }
  release_temporary(slot_);
}

void AtomicOutput::commit() {
  if (committed_) return;
  std::error_code ec;
  std::filesystem::rename(temp_, target_, ec);
  if (ec) {
    throw resource_error(target_.string() + ": cannot move the finished output into place (" +
                         ec.message() + ")");
  }
  committed_ = true;
  release_temporary(slot_);
  slot_ = -1;
}

}  // namespace crust
