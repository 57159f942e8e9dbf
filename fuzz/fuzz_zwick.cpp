// Zwick testXpert .TXT exports: crushtest::parse_zwick_export.
#include "crushtest/curve_reader.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return pebbledem::fuzz::guarded(
      [&] { (void)pebbledem::crushtest::parse_zwick_export(pebbledem::fuzz::as_text(data, size), "fuzz.TXT", "p1"); });
}
