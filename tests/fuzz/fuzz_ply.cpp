// Fuzz target: the PLY reader (vertices and faces), and its shares (ReadShare) against the
// whole read.
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  crust::fuzz::mesh_reader(crust::io::read_ply, "fuzz.ply", data, size);
  return crust::fuzz::share_reader(
      [](std::string_view d, crust::io::PointSink& sink) { crust::io::read_ply("fuzz.ply", d, sink, nullptr); },
      [](std::string_view d, const crust::ReadShare& share, crust::io::PointSink& sink) {
        return crust::io::read_ply_share("fuzz.ply", d, share, sink);
      },
      data, size);
}
