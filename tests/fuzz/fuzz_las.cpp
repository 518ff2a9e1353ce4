// Fuzz target: the LAS reader (header fields, point data record formats 0-10).
#include "fuzz_support.hpp"
#include "io/readers.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  crust::fuzz::expect_clean([&] {
    crust::io::PointSink sink;
    crust::io::read_las("fuzz.las", crust::fuzz::bytes(data, size), sink);
  });
  return 0;
}
