#include "io/table_reader.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "common/error.h"

namespace pebbledem::io {
namespace {

// Named apart from packing_csv.cpp's helpers, which trim and detect otherwise: the library's
// unity build may put the two files in one translation unit.
std::string_view trim_blanks(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r\n");
  return s.substr(first, last - first + 1);
}

char table_separator(std::string_view header) {
  for (char c : {'\t', ';', ','})
    if (header.find(c) != std::string_view::npos) return c;
  return ',';
}

std::vector<std::string> split_cells(std::string_view line, char sep) {
  std::vector<std::string> cells;
  std::string cell;
  bool quoted = false;
  for (char c : line) {
    if (c == '"') {
      quoted = !quoted;
    } else if (c == sep && !quoted) {
      cells.emplace_back(trim_blanks(cell));
      cell.clear();
    } else {
      cell.push_back(c);
    }
  }
  cells.emplace_back(trim_blanks(cell));
  return cells;
}

}  // namespace

std::optional<std::size_t> Table::find_column(std::string_view name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return i;
  return std::nullopt;
}

std::size_t Table::require_column(std::string_view name) const {
  if (auto index = find_column(name)) return *index;
  std::string have;
  for (const auto& c : columns) have += (have.empty() ? "" : ",") + c;
  throw InputError(source + ":1: missing column '" + std::string(name) + "' (header has: " + have + ")");
}

double Table::number(const TableRow& row, std::size_t column) const {
  const std::string& cell = row.cells.at(column);
  if (auto value = parse_double(cell)) return *value;
  throw InputError(source + ":" + std::to_string(row.line) + ": column '" + columns.at(column) +
                   "': expected a finite number, got '" + cell + "'");
}

std::optional<double> parse_double(std::string_view cell, bool allow_decimal_comma) {
  std::string text(trim_blanks(cell));
  if (text.empty()) return std::nullopt;
  if (allow_decimal_comma)
    for (char& c : text)
      if (c == ',') c = '.';
  if (text.front() == '+') text.erase(0, 1);
  double value = 0.0;
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end || !std::isfinite(value)) return std::nullopt;
  return value;
}

std::string read_text_file(const std::filesystem::path& path, std::size_t max_bytes) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path.string() + ": no such file");
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw InputError(path.string() + ": cannot read: " + ec.message());
  if (size > max_bytes)
    throw InputError(path.string() + ": file is " + std::to_string(size) + " bytes, above the limit of " +
                     std::to_string(max_bytes));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open");
  std::string text(size, '\0');
  in.read(text.data(), static_cast<std::streamsize>(size));
  if (static_cast<std::size_t>(in.gcount()) != size) throw InputError(path.string() + ": short read");
  return text;
}

Table parse_table(std::string_view text, std::string source) {
  Table table;
  table.source = std::move(source);
  char sep = ',';
  std::size_t line_number = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    auto end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_number;
    const std::string_view content = trim_blanks(line);
    if (content.empty() || content.front() == '#') {
      if (pos > text.size()) break;
      continue;
    }
    if (table.columns.empty()) {
      sep = table_separator(content);
      table.columns = split_cells(content, sep);
      for (const auto& column : table.columns)
        if (column.empty()) throw InputError(table.source + ":" + std::to_string(line_number) + ": empty column name in header");
    } else {
      auto cells = split_cells(content, sep);
      if (cells.size() != table.columns.size())
        throw InputError(table.source + ":" + std::to_string(line_number) + ": expected " +
                         std::to_string(table.columns.size()) + " cells, found " + std::to_string(cells.size()));
      table.rows.push_back({line_number, std::move(cells)});
    }
    if (pos > text.size()) break;
  }
  if (table.columns.empty()) throw InputError(table.source + ": empty file, expected a header line");
  return table;
}

Table read_table(const std::filesystem::path& path) { return parse_table(read_text_file(path), path.string()); }

}  // namespace pebbledem::io
