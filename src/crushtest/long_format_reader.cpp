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
  std::size_t pos = 0;
  while (pos < text.size()) {
    auto end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string line = lowercase(text.substr(pos, end - pos));
    pos = end + 1;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line.front() == '#') continue;
    return line.find("force_") != std::string::npos && line.find("travel_") != std::string::npos;
  }
  return false;
}

std::vector<LoadedCurve> parse_long_format(std::string_view text, const std::string& source,
                                           const std::string& default_pebble) {
  const io::Table table = io::parse_table(text, source);
  const UnitColumn diameter = find_unit_column(table, "diameter", {{"mm", 1e-3}, {"um", 1e-6}, {"m", 1.0}});
  const UnitColumn travel = find_unit_column(table, "travel", {{"mm", 1e-3}, {"um", 1e-6}, {"m", 1.0}});
  const UnitColumn force = find_unit_column(table, "force", {{"n", 1.0}, {"kn", 1e3}, {"mn", 1e-3}});
  std::optional<std::size_t> pebble_column;
  for (std::size_t i = 0; i < table.columns.size(); ++i)
    if (lowercase(table.columns[i]) == "pebble") pebble_column = i;
  if (table.rows.empty()) throw InputError(source + ": header only, no data rows");

  // Rows are grouped by pebble in order of first appearance; a pebble's samples keep file order.
  std::vector<LoadedCurve> pebbles;
  std::map<std::string, std::size_t> index_of;
  std::map<std::string, std::size_t> diameter_line;
  for (const auto& row : table.rows) {
    const std::string id = pebble_column ? row.cells[*pebble_column] : default_pebble;
    if (id.empty()) throw InputError(source + ":" + std::to_string(row.line) + ": empty pebble id");
    auto [it, inserted] = index_of.try_emplace(id, pebbles.size());
    if (inserted) {
      LoadedCurve loaded{id, source, CrushCurve{}, ""};
      loaded.curve->pebble = id;
      loaded.curve->source = source;
      pebbles.push_back(std::move(loaded));
    }
    LoadedCurve& pebble = pebbles[it->second];
    if (!pebble.curve) continue;  // already unusable: keep its first problem
    const std::string where = source + ":" + std::to_string(row.line) + ": ";
    try {
      const double d = table.number(row, diameter.index) * diameter.to_si;
      const double s = table.number(row, travel.index) * travel.to_si;
      const double f = table.number(row, force.index) * force.to_si;
      if (!(d > 0.0))
        throw InputError(where + "column '" + diameter.name + "': the diameter must be positive, got " + row.cells[diameter.index]);
      CrushCurve& curve = *pebble.curve;
      if (curve.size() == 0) {
        curve.diameter_m = d;
        diameter_line[id] = row.line;
      } else if (std::fabs(d - curve.diameter_m) > 1e-9 * curve.diameter_m) {
        throw InputError(where + "column '" + diameter.name + "': pebble '" + id + "' changes diameter from its value at line " +
                         std::to_string(diameter_line[id]) + " (" + row.cells[diameter.index] + ")");
      }
      curve.travel_m.push_back(s);
      curve.force_N.push_back(f);
      curve.line.push_back(row.line);
    } catch (const InputError& e) {
      pebble.problem = e.what();
      pebble.curve.reset();
    }
  }
  return pebbles;
}

}  // namespace pebbledem::crushtest
