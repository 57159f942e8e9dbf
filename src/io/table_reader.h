#pragma once
// A small reader for delimited text tables (CSV, TSV) with a header row. Keeps the line number of
// every row so that errors can name file and line. Bounded: refuses files above a size limit.
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pebbledem::io {

struct TableRow {
  std::size_t line = 0;  // 1-based line number in the file
  std::vector<std::string> cells;
};

struct Table {
  std::string source;  // file name used in error messages
  std::vector<std::string> columns;
  std::vector<TableRow> rows;

  // Index of a column by exact name, or nullopt.
  std::optional<std::size_t> find_column(std::string_view name) const;
  // Index of a column by exact name; throws InputError naming the file and the missing column.
  std::size_t require_column(std::string_view name) const;
  // The cell as a finite double; throws InputError "file:line: column 'c': expected a number".
  double number(const TableRow& row, std::size_t column) const;
};

inline constexpr std::size_t kMaxTableBytes = std::size_t{1} << 30;  // 1 GiB

// Reads a table. The separator (comma, tab or semicolon) is detected from the header line; blank
// lines and lines starting with '#' are skipped; cells are trimmed and may be double-quoted.
// Throws InputError for a missing/unreadable/oversized file, an empty file or a ragged row.
Table read_table(const std::filesystem::path& path);
Table parse_table(std::string_view text, std::string source);

// Strict number parsing: the whole cell must be a finite number (a decimal comma is accepted when
// allow_decimal_comma is set). Returns nullopt otherwise.
std::optional<double> parse_double(std::string_view cell, bool allow_decimal_comma = false);

// Reads a whole file with the size limit; throws InputError naming the file.
std::string read_text_file(const std::filesystem::path& path, std::size_t max_bytes = kMaxTableBytes);

}  // namespace pebbledem::io
