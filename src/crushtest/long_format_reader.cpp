// Long-format crush-test tables: one row per sample, pebble,diameter_<unit>,travel_<unit>,force_<unit>.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <optional>

#include "common/error.h"
#include "crushtest/curve_reader.h"
#include "io/table_reader.h"

namespace pebbledem::crushtest {
namespace {

std::string lowercase(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

struct UnitColumn {
  std::size_t index;
  double to_si;  // factor from the column's unit to SI
  std::string name;
};

struct UnitChoice {
  const char* suffix;
  double to_si;
};

// The column for `quantity` (e.g. "travel"), with its unit taken from the name. Throws InputError
// naming the header when it is missing, ambiguous or carries an unknown unit.
UnitColumn find_unit_column(const io::Table& table, const std::string& quantity, const std::vector<UnitChoice>& units) {
  // (table holds the header only: its columns and its source name)
  std::vector<UnitColumn> found;
  std::optional<std::string> unitless;
  for (std::size_t i = 0; i < table.columns.size(); ++i) {
    const std::string name = lowercase(table.columns[i]);
    bool matched = false;
    for (const auto& unit : units)
      if (name == quantity + "_" + unit.suffix) {
        found.push_back({i, unit.to_si, table.columns[i]});
        matched = true;
      }
    if (!matched && name.rfind(quantity, 0) == 0) unitless = table.columns[i];
  }
  std::string expected;
  for (const auto& unit : units) expected += (expected.empty() ? "" : ", ") + quantity + "_" + unit.suffix;
  std::string header;
  for (const auto& c : table.columns) header += (header.empty() ? "" : ",") + c;
  if (found.size() > 1)
    throw InputError(table.source + ":1: more than one " + quantity + " column ('" + found[0].name + "', '" +
                     found[1].name + "'); keep one of " + expected);
  if (found.empty()) {
    if (unitless)
      throw InputError(table.source + ":1: column '" + *unitless + "' has no known unit; name it one of " + expected);
    throw InputError(table.source + ":1: missing column " + expected + " (header has: " + header + ")");
  }
  return found.front();
}

}  // namespace

bool looks_like_long_format(std::string_view text) {
  // The header of a long-format table names at least two of its columns (pebble, diameter_<unit>,
  // travel_<unit>, force_<unit>); a Zwick export starts with "Maximum force",<value>,"N" or similar.
  std::size_t pos = 0;
  while (pos < text.size()) {
    auto end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string line = lowercase(text.substr(pos, end - pos));
    pos = end + 1;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line.front() == '#') continue;
    int names = 0;
    std::size_t start = 0;
    while (start <= line.size()) {
      std::size_t stop = line.find_first_of(",;\t", start);
      if (stop == std::string::npos) stop = line.size();
      std::string cell = line.substr(start, stop - start);
      cell.erase(0, std::min(cell.find_first_not_of(" \"\r"), cell.size()));
      for (const char* prefix : {"pebble", "diameter_", "travel", "force_"})
        if (cell.rfind(prefix, 0) == 0) {
          ++names;
          break;
        }
      start = stop + 1;
    }
    return names >= 2;
  }
  return false;
}

namespace {

// One data line split into cells without copying: separators inside double quotes do not split,
// and surrounding blanks and quotes are stripped (as the table reader does for the header).
void split_view(std::string_view line, char sep, std::vector<std::string_view>& cells) {
  cells.clear();
  bool quoted = false;
  std::size_t start = 0;
  const auto push = [&](std::size_t end) {
    std::string_view cell = line.substr(start, end - start);
    while (!cell.empty() && (cell.front() == ' ' || cell.front() == '\t' || cell.front() == '"')) cell.remove_prefix(1);
    while (!cell.empty() && (cell.back() == ' ' || cell.back() == '\t' || cell.back() == '"' || cell.back() == '\r')) cell.remove_suffix(1);
    cells.push_back(cell);
  };
  for (std::size_t i = 0; i < line.size(); ++i) {
    if (line[i] == '"') quoted = !quoted;
    else if (line[i] == sep && !quoted) {
      push(i);
      start = i + 1;
    }
  }
  push(line.size());
}

}  // namespace

std::vector<LoadedCurve> parse_long_format(std::string_view text, const std::string& source,
                                           const std::string& default_pebble) {
  // The header through the shared table reader (separator detection, quotes, empty names); the
  // rows streamed here without a string per cell, since a batch can hold millions of samples.
  std::size_t pos = 0, line_number = 0;
  std::string_view header_line;
  while (pos < text.size() && header_line.empty()) {
    auto end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_number;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string_view::npos || line[first] == '#') continue;
    header_line = line;
  }
  io::Table table = io::parse_table(header_line, source);
  const char sep = header_line.find('\t') != std::string_view::npos ? '\t' : (header_line.find(';') != std::string_view::npos ? ';' : ',');
  const UnitColumn diameter = find_unit_column(table, "diameter", {{"mm", 1e-3}, {"um", 1e-6}, {"m", 1.0}});
  const UnitColumn travel = find_unit_column(table, "travel", {{"mm", 1e-3}, {"um", 1e-6}, {"m", 1.0}});
  const UnitColumn force = find_unit_column(table, "force", {{"n", 1.0}, {"kn", 1e3}, {"mn", 1e-3}});
  std::optional<std::size_t> pebble_column;
  for (std::size_t i = 0; i < table.columns.size(); ++i)
    if (lowercase(table.columns[i]) == "pebble") pebble_column = i;
  const std::size_t columns = table.columns.size();

  // Rows are grouped by pebble in order of first appearance; a pebble's samples keep file order.
  std::vector<LoadedCurve> pebbles;
  std::map<std::string, std::size_t, std::less<>> index_of;
  std::vector<std::size_t> diameter_line;
  std::size_t current = 0;  // index of the previous row's pebble: rows usually come in runs
  bool any_row = false;
  std::vector<std::string_view> cells;
  while (pos < text.size()) {
    auto end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_number;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string_view::npos || line[first] == '#') continue;
    split_view(line, sep, cells);
    const auto where = [&] { return source + ":" + std::to_string(line_number) + ": "; };  // built only for a message
    if (cells.size() != columns)
      throw InputError(where() + "expected " + std::to_string(columns) + " cells, found " + std::to_string(cells.size()));
    any_row = true;
    const std::string_view id = pebble_column ? cells[*pebble_column] : std::string_view(default_pebble);
    if (id.empty()) throw InputError(where() + "empty pebble id");
    if (pebbles.empty() || pebbles[current].pebble != id) {
      auto it = index_of.find(id);
      if (it == index_of.end()) {
        it = index_of.emplace(std::string(id), pebbles.size()).first;
        LoadedCurve loaded{std::string(id), source, CrushCurve{}, ""};
        loaded.curve->pebble = loaded.pebble;
        loaded.curve->source = source;
        pebbles.push_back(std::move(loaded));
        diameter_line.push_back(0);
      }
      current = it->second;
    }
    LoadedCurve& pebble = pebbles[current];
    if (!pebble.curve) continue;  // already unusable: keep its first problem
    const auto number = [&](const UnitColumn& column) {
      const auto value = io::parse_double(cells[column.index]);
      if (!value)
        throw InputError(where() + "column '" + column.name + "': expected a finite number, got '" + std::string(cells[column.index]) + "'");
      return *value * column.to_si;
    };
    try {
      const double d = number(diameter), s = number(travel), f = number(force);
      if (!(d > 0.0))
        throw InputError(where() + "column '" + diameter.name + "': the diameter must be positive, got " + std::string(cells[diameter.index]));
      CrushCurve& curve = *pebble.curve;
      if (curve.size() == 0) {
        curve.diameter_m = d;
        diameter_line[current] = line_number;
      } else if (std::fabs(d - curve.diameter_m) > 1e-9 * curve.diameter_m) {
        throw InputError(where() + "column '" + diameter.name + "': pebble '" + pebble.pebble + "' changes diameter from its value at line " +
                         std::to_string(diameter_line[current]) + " (" + std::string(cells[diameter.index]) + ")");
      }
      curve.travel_m.push_back(s);
      curve.force_N.push_back(f);
      curve.line.push_back(line_number);
    } catch (const InputError& e) {
      pebble.problem = e.what();
      pebble.curve.reset();
    }
  }
  if (!any_row) throw InputError(source + ": header only, no data rows");
  return pebbles;
}

}  // namespace pebbledem::crushtest
