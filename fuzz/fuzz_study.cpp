// Study files (TOML with [[bed]] tables naming run configs): io::read_study, with a valid bed
// config "bed.toml" beside the fuzzed study so that inputs can reach the per-bed checks.
#include "fuzz_common.h"
#include "io/study_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool ready = [] {
    pebbledem::fuzz::write_scratch("bed.toml", "[bed]\nn_pebbles = 100\n");
    return true;
  }();
  (void)ready;
  const auto path = pebbledem::fuzz::write_scratch("study.toml", pebbledem::fuzz::as_text(data, size));
  return pebbledem::fuzz::guarded([&] { (void)pebbledem::io::read_study(path); });
}
