#pragma once
// A small binary archive for checkpoints: little-endian fixed-width integers, IEEE doubles bit for
// bit, length-prefixed strings and vectors. One `serialize(archive, value)` per type serves both
// directions, so the writer and the reader cannot drift apart. The reader treats its input as
// hostile: every length is checked against the bytes left before anything is allocated, so a
// truncated or forged file is an InputError, never a crash or an unbounded allocation.
#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <fmt/format.h>

#include "common/error.h"

namespace pebbledem::io {

static_assert(std::endian::native == std::endian::little, "checkpoints are written little-endian");

class ArchiveWriter {
 public:
  static constexpr bool reading = false;
  // Keeps the bytes (bytes()).
  ArchiveWriter() = default;
  // Hands the bytes to `sink` in pieces of about `piece_bytes` instead, and an array of that size
  // or more straight from its own memory, so that the encoding of a checkpoint is never held whole
  // (for a large bed as much again as the state it encodes: docs/performance.md, "A run's memory").
  // finish() hands over the rest.
  explicit ArchiveWriter(std::function<void(std::string_view)> sink, std::size_t piece_bytes = std::size_t{1} << 20)
      : sink_(std::move(sink)), piece_bytes_(piece_bytes) {}
  template <class T>
  void scalar(T& v) {
    static_assert(std::is_arithmetic_v<T>);
    if constexpr (std::is_same_v<T, bool>) {
      const std::uint8_t b = v ? 1 : 0;
      append(reinterpret_cast<const char*>(&b), 1);
    } else {
      append(reinterpret_cast<const char*>(&v), sizeof v);
    }
  }
  void count(std::size_t& n) {
    std::uint64_t v = n;
    scalar(v);
  }
  template <class T>
  void array(T* data, std::size_t n) {
    if (n) append(reinterpret_cast<const char*>(data), n * sizeof(T));
  }
  std::string& bytes() { return out_; }
  void finish() {
    if (sink_ && !out_.empty()) sink_(out_), out_.clear();
  }

 private:
  void append(const char* data, std::size_t n) {
    if (!sink_) return void(out_.append(data, n));
    if (n >= piece_bytes_) {
      finish();
      sink_(std::string_view(data, n));
      return;
    }
    out_.append(data, n);
    if (out_.size() >= piece_bytes_) finish();
  }
  std::string out_;
  std::function<void(std::string_view)> sink_;
  std::size_t piece_bytes_ = 0;
};

class ArchiveReader {
 public:
  static constexpr bool reading = true;
  ArchiveReader(std::string_view data, std::string source) : data_(data), source_(std::move(source)) {}
  template <class T>
  void scalar(T& v) {
    static_assert(std::is_arithmetic_v<T>);
    if constexpr (std::is_same_v<T, bool>) {
      std::uint8_t b = 0;
      take(&b, 1);
      if (b > 1) fail("a flag is neither 0 nor 1");
      v = b != 0;
    } else {
      take(&v, sizeof v);
    }
  }
  // A count of elements of `element_size` bytes each that must still fit in the input.
  void count(std::size_t& n, std::size_t element_size = 1) {
    std::uint64_t v = 0;
    scalar(v);
    if (v > (data_.size() - pos_) / std::max<std::size_t>(1, element_size)) fail(fmt::format("a length of {} runs past the end", v));
    n = static_cast<std::size_t>(v);
  }
  template <class T>
  void array(T* data, std::size_t n) {
    take(data, n * sizeof(T));
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(fmt::format("{}: corrupt or truncated checkpoint at byte {}: {}", source_, pos_, what));
  }
  bool at_end() const { return pos_ == data_.size(); }

 private:
  void take(void* to, std::size_t n) {
    if (n > data_.size() - pos_) fail("unexpected end of data");
    if (n) std::memcpy(to, data_.data() + pos_, n);
    pos_ += n;
  }
  std::string_view data_;
  std::size_t pos_ = 0;
  std::string source_;
};

// --- serialize() for the building blocks ---

template <class A, class T>
  requires std::is_arithmetic_v<T>
void serialize(A& a, T& v) {
  a.scalar(v);
}

template <class A>
void serialize(A& a, std::string& s, std::size_t max_size = std::size_t{1} << 26) {
  std::size_t n = s.size();
  a.count(n);
  if constexpr (A::reading) {
    if (n > max_size) a.fail(fmt::format("a text of {} bytes (limit {})", n, max_size));
    s.resize(n);
  }
  a.array(s.data(), n);
}

template <class A, class T>
void serialize(A& a, std::vector<T>& v) {
  std::size_t n = v.size();
  if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
    if constexpr (A::reading) {
      a.count(n, sizeof(T));
      v.resize(n);
    } else {
      a.count(n);
    }
    a.array(v.data(), n);
  } else {
    // Elements of variable size: each takes at least one byte, which bounds the count.
    if constexpr (A::reading) {
      a.count(n, 1);
      v.clear();
      v.resize(n);
    } else {
      a.count(n);
    }
    for (auto& e : v) serialize(a, e);
  }
}

template <class A, class T, std::size_t N>
void serialize(A& a, std::array<T, N>& v) {
  for (auto& e : v) serialize(a, e);
}

template <class A, class T>
void serialize(A& a, std::optional<T>& v) {
  bool present = v.has_value();
  serialize(a, present);
  if constexpr (A::reading) {
    if (present) v.emplace();
    else v.reset();
  }
  if (present) serialize(a, *v);
}

}  // namespace pebbledem::io
