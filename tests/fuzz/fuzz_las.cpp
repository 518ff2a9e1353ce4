// Fuzz target: the LAS reader (header fields, point data record formats 0-10), and its shares
// (ReadShare) against the whole read.
#include "fuzz_support.hpp"
#include "io/readers.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  crust::fuzz::expect_clean([&] {
    crust::io::PointSink sink;
    crust::io::read_las("fuzz.las", crust::fuzz::bytes(data, size), sink);
  });
  return crust::fuzz::share_reader(
      [](std::string_view d, crust::io::PointSink& sink) { crust::io::read_las("fuzz.las", d, sink); },
      [](std::string_view d, const crust::ReadShare& share, crust::io::PointSink& sink) {
        crust::io::read_las_share("fuzz.las", d, share, sink);
        return true;
      },
      data, size);
}
