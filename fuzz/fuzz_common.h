#pragma once
// libFuzzer harness shared by the reader targets: a reader may reject its input only with
// pebbledem::InputError (a clean one-line refusal); any other exception, like any crash, leak,
// out-of-bounds access or undefined behaviour (ASan/UBSan), is a finding.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <system_error>
#include <unistd.h>

#include "common/error.h"

namespace pebbledem::fuzz {

template <class F>
int guarded(F&& read) {
  try {
    read();
  } catch (const InputError&) {
    // A clean rejection.
  } catch (const std::exception& e) {
    std::fprintf(stderr, "reader threw a non-InputError exception: %s\n", e.what());
    std::abort();
  }
  return 0;
}

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// A private scratch folder for readers that take a path (one per fuzzing process), removed when
// the process exits normally (a crash leaves it, with the input that caused it).
struct ScratchFolder {
  std::filesystem::path dir = std::filesystem::temp_directory_path() / ("pebbledem_fuzz_" + std::to_string(::getpid()));
  ScratchFolder() { std::filesystem::create_directories(dir); }
  ~ScratchFolder() {
    std::error_code ignored;
    std::filesystem::remove_all(dir, ignored);
  }
};
inline const std::filesystem::path& scratch() {
  static const ScratchFolder folder;
  return folder.dir;
}

inline std::filesystem::path write_scratch(const std::string& name, std::string_view content) {
  const auto path = scratch() / name;
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(content.data(), static_cast<std::streamsize>(content.size()));
  return path;
}

}  // namespace pebbledem::fuzz
