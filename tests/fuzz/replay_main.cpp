// Runs a fuzz target over every file of the given directories, once each, without libFuzzer:
// the seed corpus and every input that once crashed a reader, as a ctest regression test of
// the ordinary build (tests/fuzz/CMakeLists.txt). Exits non-zero when a directory is missing
// or empty; a finding aborts, as under libFuzzer.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

int main(int argc, char** argv) {
  std::size_t files = 0;
  for (int i = 1; i < argc; ++i) {
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(argv[i], ec)) {
      if (!entry.is_regular_file()) continue;
      std::ifstream in(entry.path(), std::ios::binary);
      const std::vector<char> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
      LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
      ++files;
    }
    if (ec) {
      std::fprintf(stderr, "%s: cannot read the corpus (%s)\n", argv[i], ec.message().c_str());
      return 2;
    }
  }
  std::printf("%zu inputs, none crashed\n", files);
  return files > 0 ? 0 : 2;
}
