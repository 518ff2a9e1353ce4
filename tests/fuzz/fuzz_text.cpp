// Fuzz target: the text point reader (XYZ, CSV and the .pts conventions), the first byte
// choosing the .pts mode.
#include "fuzz_support.hpp"
#include "io/readers.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  crust::fuzz::expect_clean([&] {
    crust::io::PointSink sink;
    crust::io::read_text_points("fuzz.xyz", crust::fuzz::bytes(data + 1, size - 1), (data[0] & 1) != 0, sink);
  });
  return 0;
}
