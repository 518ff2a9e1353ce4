// Fuzz target: the PLY reader (vertices and faces).
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return crust::fuzz::mesh_reader(crust::io::read_ply, "fuzz.ply", data, size);
}
