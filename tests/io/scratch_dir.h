#pragma once
// A fresh, empty scratch folder per test name and process, for tests that write files; removed
// when the process ends (tests/scratch_registry.h).
#include <unistd.h>

#include <filesystem>
#include <string>

#include "../scratch_registry.h"

namespace pebbledem::io_test {

inline std::filesystem::path scratch(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / ("pebbledem_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  test_support::ScratchRegistry::remove_at_exit(dir);
  return dir;
}

}  // namespace pebbledem::io_test
