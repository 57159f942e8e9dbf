// Checkpoints: io::decode_checkpoint. The payload is guarded by a size and an FNV-1a checksum in
// the header, which random mutations would almost never satisfy; the harness rewrites both for
// the mutated payload so that the fuzzer reaches the payload's parser and validation (a forged
// file can do the same). Every 4th input is left as it is, to fuzz the header checks too.
#include <cstring>
#include <string>

#include "fuzz_common.h"
#include "io/checkpoint.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  // magic (8), format (4), version length (8) and text, two hashes, size, sum (8 each).
  if (bytes.size() >= 20 && (size % 4) != 0) {
    std::uint64_t version_length = 0;
    std::memcpy(&version_length, bytes.data() + 12, 8);
    if (version_length <= 64 && bytes.size() >= 20 + version_length + 32) {
      const std::size_t start = 20 + static_cast<std::size_t>(version_length) + 32;
      const std::uint64_t payload = bytes.size() - start;
      const std::uint64_t sum = pebbledem::io::fnv1a(std::string_view(bytes).substr(start));
      std::memcpy(bytes.data() + start - 16, &payload, 8);
      std::memcpy(bytes.data() + start - 8, &sum, 8);
    }
  }
  return pebbledem::fuzz::guarded([&] { (void)pebbledem::io::decode_checkpoint(bytes, "fuzz.bin"); });
}
