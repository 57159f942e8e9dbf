#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "common/error.h"
#include "io/atomic_file.h"
#include "io/table_reader.h"

#include "scratch_dir.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace io_atomic_file_test {

using namespace pebbledem;
namespace fs = std::filesystem;

using io_test::scratch;

TEST(AtomicFile, UncommittedWriteLeavesPreviousContent) {
  const auto dir = scratch("atomic");
  const auto path = dir / "out.csv";
  io::write_file_atomically(path, "old\n");
  {
    io::AtomicFile file(path);
    file.stream() << "new but unfinished";
    // no commit: simulates an exception in the middle of writing
  }
  EXPECT_EQ(io::read_text_file(path), "old\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);  // no temp left
  fs::remove_all(dir);
}

TEST(AtomicFile, CommitReplaces) {
  const auto dir = scratch("atomic2");
  const auto path = dir / "out.csv";
  io::write_file_atomically(path, "old\n");
  io::write_file_atomically(path, "new\n");
  EXPECT_EQ(io::read_text_file(path), "new\n");
  fs::remove_all(dir);
}

TEST(OutputDir, RefusesNonEmptyFolderWithoutForce) {
  const auto dir = scratch("outdir");
  io::write_file_atomically(dir / "summary.json", "{}");
  EXPECT_THROW(io::prepare_output_dir(dir, false), InputError);
  EXPECT_NO_THROW(io::prepare_output_dir(dir, true));
  EXPECT_NO_THROW(io::prepare_output_dir(dir / "fresh", false));
  EXPECT_TRUE(fs::is_directory(dir / "fresh"));
  fs::remove_all(dir);
}

}  // namespace io_atomic_file_test
}  // namespace
