// Crush tests in long format (pebble,diameter_mm,travel_mm,force_N): crushtest::parse_long_format.
#include "crushtest/curve_reader.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return pebbledem::fuzz::guarded([&] {
    const auto text = pebbledem::fuzz::as_text(data, size);
    (void)pebbledem::crushtest::looks_like_long_format(text);
    (void)pebbledem::crushtest::parse_long_format(text, "fuzz.csv", "p1");
  });
}
