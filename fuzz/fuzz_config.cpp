// Run configs (TOML): io::parse_config.
#include "fuzz_common.h"
#include "io/config_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return pebbledem::fuzz::guarded([&] { (void)pebbledem::io::parse_config(pebbledem::fuzz::as_text(data, size), "fuzz.toml"); });
}
