// Zwick testXpert exports (.TXT, one pebble per file), as described in
// ../shared/data/crush-tests/README.md:
//   "Maximum force",8.91432,"N"
//   "Gage length ",0.463305,"mm"        <- the pebble diameter
//   "Strain energy",0.027637,"mJ"
//   "Standard travel","Standard force"
//   "mm","N"
//   0,0.181056
// Header lines vary; the separator is a comma or a tab, and with a tab (or semicolon) the decimal
// mark may be a comma. Units are read from the file, not assumed.
#include <cctype>
#include <map>
#include <optional>

#include "common/error.h"
#include "crushtest/curve_reader.h"
#include "io/table_reader.h"

namespace pebbledem::crushtest {
namespace {

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return {};
  return s.substr(first, s.find_last_not_of(" \t\r\n") - first + 1);
}

std::string lowercase(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

struct SplitLine {
  std::vector<std::string> cells;
  bool decimal_comma = false;  // the separator is not a comma, so a comma is a decimal mark
};

SplitLine split(std::string_view line) {
  const char sep = line.find('\t') != std::string_view::npos ? '\t' : (line.find(';') != std::string_view::npos ? ';' : ',');
  SplitLine out{{}, sep != ','};
  std::string cell;
  bool quoted = false;
  for (char c : line) {
    if (c == '"') quoted = !quoted;
    else if (c == sep && !quoted) {
      out.cells.emplace_back(trim(cell));
      cell.clear();
    } else cell.push_back(c);
  }
  out.cells.emplace_back(trim(cell));
  return out;
}

std::optional<double> unit_factor(const std::string& unit, const std::map<std::string, double>& known) {
  auto it = known.find(lowercase(unit));
  return it == known.end() ? std::nullopt : std::optional<double>(it->second);
}

const std::map<std::string, double> kLengthUnits{{"mm", 1e-3}, {"um", 1e-6}, {"\xC2\xB5m", 1e-6}, {"m", 1.0}};
const std::map<std::string, double> kForceUnits{{"n", 1.0}, {"kn", 1e3}, {"mn", 1e-3}};
const std::map<std::string, double> kEnergyUnits{{"mj", 1e-3}, {"nmm", 1e-3}, {"j", 1.0}, {"nm", 1.0}};

struct HeaderValue {
  double value;
  std::string unit;
  std::size_t line;
};

}  // namespace

LoadedCurve parse_zwick_export(std::string_view text, const std::string& source, const std::string& pebble) {
  LoadedCurve loaded{pebble, source, std::nullopt, ""};
  try {
    CrushCurve curve;
    curve.pebble = pebble;
    curve.source = source;
    std::map<std::string, HeaderValue> header;
    std::optional<std::size_t> travel_column, force_column;
    double travel_to_si = 0.0, force_to_si = 0.0;
    std::size_t names_line = 0;
    std::vector<std::string> column_names;
    enum class Part { metadata, units, data } part = Part::metadata;

    std::size_t pos = 0, line_number = 0;
    while (pos < text.size()) {
      auto end = text.find('\n', pos);
      if (end == std::string_view::npos) end = text.size();
      const std::string_view raw = trim(text.substr(pos, end - pos));
      pos = end + 1;
      ++line_number;
      if (raw.empty()) continue;
      const SplitLine line = split(raw);
      const std::string where = source + ":" + std::to_string(line_number) + ": ";
      if (part == Part::metadata) {
        const auto value = line.cells.size() >= 2 ? io::parse_double(line.cells[1], line.decimal_comma) : std::nullopt;
        if (value) {
          header[lowercase(line.cells[0])] = {*value, line.cells.size() >= 3 ? line.cells[2] : "", line_number};
          continue;
        }
        // The first line without a value names the columns; find travel and force among them.
        column_names = line.cells;
        names_line = line_number;
        for (std::size_t i = 0; i < column_names.size(); ++i) {
          const std::string name = lowercase(column_names[i]);
          if (!travel_column && name.find("travel") != std::string::npos) travel_column = i;
          if (!force_column && name.find("force") != std::string::npos) force_column = i;
        }
        if (!travel_column || !force_column)
          throw InputError(where + "expected a column line naming the travel and force columns (e.g. \"Standard travel\",\"Standard force\"), got '" +
                           std::string(raw) + "'");
        part = Part::units;
        continue;
      }
      if (part == Part::units) {
        const auto unit_of = [&](std::size_t column) { return column < line.cells.size() ? line.cells[column] : std::string(); };
        const auto travel_unit = unit_factor(unit_of(*travel_column), kLengthUnits);
        const auto force_unit = unit_factor(unit_of(*force_column), kForceUnits);
        if (!travel_unit || !force_unit)
          throw InputError(where + "expected the unit line under line " + std::to_string(names_line) +
                           " (travel in mm, um or m; force in N, kN or mN), got '" + std::string(raw) + "'");
        travel_to_si = *travel_unit;
        force_to_si = *force_unit;
        part = Part::data;
        continue;
      }
      const std::size_t needed = std::max(*travel_column, *force_column) + 1;
      if (line.cells.size() < needed)
        throw InputError(where + "expected " + std::to_string(needed) + " cells, found " + std::to_string(line.cells.size()));
      const auto s = io::parse_double(line.cells[*travel_column], line.decimal_comma);
      const auto f = io::parse_double(line.cells[*force_column], line.decimal_comma);
      if (!s) throw InputError(where + "travel: expected a finite number, got '" + line.cells[*travel_column] + "'");
      if (!f) throw InputError(where + "force: expected a finite number, got '" + line.cells[*force_column] + "'");
      curve.travel_m.push_back(*s * travel_to_si);
      curve.force_N.push_back(*f * force_to_si);
      curve.line.push_back(line_number);
    }
    if (part != Part::data) throw InputError(source + ": no data: expected a column line, a unit line and force-travel rows");

    const auto get = [&](const std::string& key, const std::map<std::string, double>& units) -> std::optional<double> {
      auto it = header.find(key);
      if (it == header.end()) return std::nullopt;
      const auto factor = unit_factor(it->second.unit, units);
      if (!factor)
        throw InputError(source + ":" + std::to_string(it->second.line) + ": \"" + key + "\" has unknown unit '" + it->second.unit + "'");
      return it->second.value * *factor;
    };
    const auto diameter = get("gage length", kLengthUnits);
    if (!diameter) throw InputError(source + ": no \"Gage length\" header line (the pebble diameter)");
    if (!(*diameter > 0.0))
      throw InputError(source + ":" + std::to_string(header["gage length"].line) + ": \"Gage length\" (the pebble diameter) must be positive");
    curve.diameter_m = *diameter;
    curve.machine.max_force_N = get("maximum force", kForceUnits);
    curve.machine.strain_energy_J = get("strain energy", kEnergyUnits);
    curve.machine.travel_at_max_force_m = get("deformation at maximum force", kLengthUnits);
    curve.machine.preload_N = get("pre-load", kForceUnits);
    loaded.curve = std::move(curve);
  } catch (const InputError& e) {
    loaded.problem = e.what();
  }
  return loaded;
}

}  // namespace pebbledem::crushtest
