// Fuzz target: the TOML config and job loader (every key's type and range, the job's inputs
// and output patterns), through a file as crust reads it.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "crust/pipeline/config.hpp"
#include "crust/pipeline/job.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("crust-fuzz-config-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  const std::filesystem::path file = dir / "job.toml";
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  crust::fuzz::expect_clean([&] {
    crust::Config config;
    crust::load_config_file(file, config);
    (void)crust::job_items(config.job, dir);
  });
  return 0;
}
