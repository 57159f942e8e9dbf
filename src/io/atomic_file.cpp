#include "io/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <stdexcept>

#include "common/error.h"

namespace pebbledem::io {
namespace fs = std::filesystem;

namespace {
fs::path make_temp_name(const fs::path& final_path) {
  static std::atomic<unsigned> counter{0};
  fs::path temp = final_path;
  temp += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  return temp;
}

}  // namespace

void fsync_file(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

AtomicFile::AtomicFile(fs::path final_path)
    : final_path_(std::move(final_path)), temp_path_(make_temp_name(final_path_)) {
  out_.open(temp_path_, std::ios::out | std::ios::trunc | std::ios::binary);
  if (!out_) throw std::runtime_error("cannot write " + temp_path_.string());
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    std::error_code ignored;
    fs::remove(temp_path_, ignored);
  }
}

void AtomicFile::commit() {
  out_.flush();
  if (!out_) throw std::runtime_error("write failed: " + temp_path_.string());
  out_.close();
  fsync_file(temp_path_);
  std::error_code ec;
  fs::rename(temp_path_, final_path_, ec);
  if (ec) throw std::runtime_error("cannot rename " + temp_path_.string() + " to " + final_path_.string() + ": " + ec.message());
  committed_ = true;
  fsync_file(final_path_.has_parent_path() ? final_path_.parent_path() : fs::path("."));
}

void write_file_atomically(const fs::path& path, std::string_view content) {
  AtomicFile file(path);
  file.stream().write(content.data(), static_cast<std::streamsize>(content.size()));
  file.commit();
}

void prepare_output_dir(const fs::path& dir, bool force) {
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) throw InputError(dir.string() + ": exists and is not a folder");
    if (!fs::is_empty(dir, ec) && !force)
      throw InputError(dir.string() + ": results folder exists and is not empty; choose another --out or pass --force");
    return;
  }
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir.string() + ": cannot create results folder: " + ec.message());
}

}  // namespace pebbledem::io
