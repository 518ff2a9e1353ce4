// Fuzz target: the text point reader (XYZ, CSV and the .pts conventions), the first byte
// choosing the .pts mode; and its shares (ReadShare) against the whole read.
#include "fuzz_support.hpp"
#include "io/readers.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  crust::fuzz::expect_clean([&] {
    crust::io::PointSink sink;
    crust::io::read_text_points("fuzz.xyz", crust::fuzz::bytes(data + 1, size - 1), (data[0] & 1) != 0, sink);
  });
  const bool pts = (data[0] & 1) != 0;  // the shares of the same bytes against the whole read
  return crust::fuzz::share_reader(
      [pts](std::string_view d, crust::io::PointSink& sink) { crust::io::read_text_points("fuzz.xyz", d, pts, sink); },
      [pts](std::string_view d, const crust::ReadShare& share, crust::io::PointSink& sink) {
        crust::io::read_text_share("fuzz.xyz", d, pts, share, sink);
        return true;
      },
      data + 1, size - 1);
}
