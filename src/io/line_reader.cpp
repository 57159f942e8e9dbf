#include "io/line_reader.h"

#include <cstring>

#include "common/error.h"

namespace pebbledem::io {

namespace {
constexpr std::size_t kChunkBytes = std::size_t{1} << 16;
}

LineReader::LineReader(const std::filesystem::path& path, std::size_t max_line_bytes)
    : source_(path.string()), max_line_(max_line_bytes) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(source_ + ": no such file");
  file_size_ = std::filesystem::file_size(path, ec);
  if (ec) throw InputError(source_ + ": cannot read: " + ec.message());
  in_.open(path, std::ios::binary);
  if (!in_) throw InputError(source_ + ": cannot open");
  // Room for one whole line plus a chunk, so a refill after compaction always reads something.
  buffer_.resize(max_line_ + kChunkBytes + 1);
}

void LineReader::fill() {
  if (begin_ > 0) {
    std::memmove(buffer_.data(), buffer_.data() + begin_, end_ - begin_);
    end_ -= begin_;
    begin_ = 0;
  }
  in_.read(buffer_.data() + end_, static_cast<std::streamsize>(buffer_.size() - end_));
  const auto got = static_cast<std::size_t>(in_.gcount());
  if (in_.bad()) throw InputError(source_ + ": read error after line " + std::to_string(line_number_));
  end_ += got;
  if (got == 0 || in_.eof()) eof_ = true;
}

bool LineReader::next(std::string_view& line) {
  for (;;) {
    const char* start = buffer_.data() + begin_;
    const std::size_t available = end_ - begin_;
    const void* newline = available > 0 ? std::memchr(start, '\n', available) : nullptr;
    std::size_t length = 0;
    if (newline != nullptr) {
      length = static_cast<std::size_t>(static_cast<const char*>(newline) - start);
    } else if (available > max_line_ || (eof_ && available > 0)) {
      length = available;
    } else if (eof_) {
      return false;
    } else {
      fill();
      continue;
    }
    if (length > max_line_)
      throw InputError(source_ + ":" + std::to_string(line_number_ + 1) + ": line longer than " +
                       std::to_string(max_line_) + " bytes");
    begin_ += std::min(length + 1, available);
    ++line_number_;
    line = std::string_view(start, length);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    return true;
  }
}

}  // namespace pebbledem::io
