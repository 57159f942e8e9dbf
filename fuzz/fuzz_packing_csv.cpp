// Packing CSV: io::parse_packing_csv with a small row limit, then into a particle store.
#include "dem/particles.h"
#include "fuzz_common.h"
#include "io/packing_csv.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const pebbledem::io::PackingDefaults defaults = pebbledem::io::packing_defaults(pebbledem::scenario::RunConfig{});
  return pebbledem::fuzz::guarded([&] {
    const auto packing = pebbledem::io::parse_packing_csv(pebbledem::fuzz::as_text(data, size), "fuzz.csv", defaults, 10'000);
    pebbledem::dem::ParticleStore store;
    pebbledem::io::add_to_store(packing, store);
  });
}
