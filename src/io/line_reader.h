#pragma once
// Reads a text file line by line through a fixed buffer, so that a reader's memory is bounded by
// what it keeps, not by the file: a multi-gigabyte packing streams through, and a file with no line
// breaks is refused at the line limit instead of being swallowed whole.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

namespace pebbledem::io {

inline constexpr std::size_t kMaxLineBytes = std::size_t{1} << 20;  // 1 MiB

class LineReader {
 public:
  // Throws InputError "<file>: no such file" or "<file>: cannot open".
  explicit LineReader(const std::filesystem::path& path, std::size_t max_line_bytes = kMaxLineBytes);

  // The next line without its "\n" or "\r\n"; false at the end of the file. The view stays valid
  // until the next call. Throws InputError "<file>:<line>: line longer than N bytes" or on a read
  // error.
  bool next(std::string_view& line);

  std::size_t line_number() const { return line_number_; }  // of the line last returned, 1-based
  std::uintmax_t file_size() const { return file_size_; }
  const std::string& source() const { return source_; }

 private:
  void fill();

  std::string source_;
  std::ifstream in_;
  std::vector<char> buffer_;
  std::size_t begin_ = 0, end_ = 0;  // unread bytes are buffer_[begin_, end_)
  std::size_t max_line_;
  std::size_t line_number_ = 0;
  std::uintmax_t file_size_ = 0;
  bool eof_ = false;
};

}  // namespace pebbledem::io
