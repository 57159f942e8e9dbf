#pragma once
// Scratch folders that tests create under the system's temporary folder are removed when the test
// process ends, pass or fail, so that repeated runs do not fill /tmp (a CI machine runs the suite
// three times). PEBBLEDEM_KEEP_SCRATCH=1 keeps them, to look at what a failing test wrote.
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <system_error>
#include <vector>

namespace pebbledem::test_support {

class ScratchRegistry {
 public:
  static void remove_at_exit(const std::filesystem::path& dir) {
    ScratchRegistry& r = instance();
    const std::lock_guard lock(r.mutex_);
    r.dirs_.push_back(dir);
  }

  ~ScratchRegistry() {
    if (std::getenv("PEBBLEDEM_KEEP_SCRATCH")) return;
    for (const auto& dir : dirs_) {
      std::error_code ignored;  // a folder a test removed itself, or one still busy: nothing to do
      std::filesystem::remove_all(dir, ignored);
    }
  }

 private:
  static ScratchRegistry& instance() {
    static ScratchRegistry registry;
    return registry;
  }
  std::mutex mutex_;
  std::vector<std::filesystem::path> dirs_;
};

}  // namespace pebbledem::test_support
