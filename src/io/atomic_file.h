#pragma once
// Outputs are complete or absent: each file is written under a temporary name in the same folder,
// flushed, and renamed over the final name only when complete. A crash at any instant leaves the
// previous version (or nothing) in place, never a truncated file.
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace pebbledem::io {

class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path final_path);
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile();  // removes the temporary file unless commit() succeeded

  std::ofstream& stream() { return out_; }
  const std::filesystem::path& temporary_path() const { return temp_path_; }
  // Flushes, fsyncs and renames onto the final name, then fsyncs the folder so that the rename
  // itself survives a power cut. Throws std::runtime_error on failure.
  void commit();

 private:
  std::filesystem::path final_path_;
  std::filesystem::path temp_path_;
  std::ofstream out_;
  bool committed_ = false;
};

// Flushes a file's (or a folder's) data to disk.
void fsync_file(const std::filesystem::path& path);

// Writes the whole content atomically.
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

// A results folder: refused if it exists and holds files, unless force is set.
// Creates it (and parents) otherwise. Throws InputError naming the folder.
void prepare_output_dir(const std::filesystem::path& dir, bool force);

}  // namespace pebbledem::io
