#include "crust/work_directory.hpp"

#include <system_error>

#include <spdlog/spdlog.h>

#include "crust/error.hpp"
#include "crust/interrupt.hpp"

namespace crust {

namespace fs = std::filesystem;

fs::path default_work_directory(const fs::path& output) {
  return output.parent_path() / (output.stem().string() + ".crust-work");
}

WorkDirectory::WorkDirectory(fs::path path, bool keep) : path_(std::move(path)), keep_(keep) {
  std::error_code ec;
  if (fs::exists(path_, ec)) {
    if (!fs::is_directory(path_, ec)) {
      throw resource_error(path_.string() + ": the work directory is not a directory");
    }
    for (const auto& entry : fs::directory_iterator(path_, ec)) existing_.insert(entry.path());
  } else {
    fs::create_directories(path_, ec);
    if (ec) throw resource_error(path_.string() + ": cannot create the work directory (" + ec.message() + ")");
    created_ = true;
  }
  if (keep_) return;
  // Files the stages leave here, for a clean stop on Ctrl-C (their temporaries register
  // themselves through AtomicOutput).
  for (const char* name : {"points.bin", "cells.vdb"}) {
    const fs::path file = path_ / name;
    if (!existing_.contains(file)) slots_.push_back(register_temporary(file.c_str()));
  }
  if (created_) slots_.push_back(register_temporary(path_.c_str(), true));
}

WorkDirectory::~WorkDirectory() {
  for (const int slot : slots_) release_temporary(slot);
  if (keep_) return;
  std::error_code ec;
  if (created_) {
    fs::remove_all(path_, ec);
  } else {
    std::vector<fs::path> added;
    for (const auto& entry : fs::directory_iterator(path_, ec)) {
      if (!existing_.contains(entry.path())) added.push_back(entry.path());
    }
    for (const fs::path& p : added) fs::remove_all(p, ec);
  }
  if (ec) spdlog::warn("{}: could not remove the work directory: {}", path_.string(), ec.message());
}

}  // namespace crust
