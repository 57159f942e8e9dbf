// Fit summaries (summary.json of `pebbledem fit`) as a run config's from_fit reads them:
// scenario::read_fit_distribution for kappa and for the strain energy.
#include "fuzz_common.h"
#include "scenario/pebble_properties.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = pebbledem::fuzz::write_scratch("summary.json", pebbledem::fuzz::as_text(data, size)).string();
  pebbledem::fuzz::guarded([&] { (void)pebbledem::scenario::read_fit_distribution(path, "kappa", "li4sio4"); });
  return pebbledem::fuzz::guarded([&] { (void)pebbledem::scenario::read_fit_distribution(path, "strain_energy_J", ""); });
}
