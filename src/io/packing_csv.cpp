#include "io/packing_csv.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <stdexcept>

#include "common/error.h"
#include "io/atomic_file.h"
#include "io/config_schema.h"
#include "io/line_reader.h"
#include "io/units.h"

namespace pebbledem::io {
namespace {

// A column of the format: base name, unit dimension, where it lands, what values make sense.
struct ColumnSpec {
  std::string_view base;
  Dimension dimension;
  std::vector<double> Packing::*field;
  bool required;
  Range range;
  std::string_view what;  // for "expected <what> <range>"
};

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr Range kAny{};
constexpr Range kPositive{0.0, kInfinity, true, false};
constexpr Range kNonNegative{0.0, kInfinity, false, false};
constexpr Range kPoisson{-1.0, 0.5, true, true};

// In the order they are written. The id column is handled apart (an integer, not a quantity).
const std::vector<ColumnSpec>& column_specs() {
  static const std::vector<ColumnSpec> specs{
      {"x", Dimension::length, &Packing::x, true, kAny, "a position"},
      {"y", Dimension::length, &Packing::y, true, kAny, "a position"},
      {"z", Dimension::length, &Packing::z, true, kAny, "a position"},
      {"r", Dimension::length, &Packing::radius, true, kPositive, "a radius"},
      {"density", Dimension::density, &Packing::density, false, kPositive, "a density"},
      {"E", Dimension::stress, &Packing::youngs_modulus, false, kPositive, "a Young's modulus"},
      {"poisson_ratio", Dimension::none, &Packing::poisson_ratio, false, kPoisson, "a Poisson ratio"},
      {"crush_energy", Dimension::energy, &Packing::crush_energy, false, kNonNegative, "a crush energy"},
      {"vx", Dimension::velocity, &Packing::vx, false, kAny, "a velocity"},
      {"vy", Dimension::velocity, &Packing::vy, false, kAny, "a velocity"},
      {"vz", Dimension::velocity, &Packing::vz, false, kAny, "a velocity"},
      {"wx", Dimension::angular_velocity, &Packing::wx, false, kAny, "an angular velocity"},
      {"wy", Dimension::angular_velocity, &Packing::wy, false, kAny, "an angular velocity"},
      {"wz", Dimension::angular_velocity, &Packing::wz, false, kAny, "an angular velocity"},
  };
  return specs;
}

std::string canonical_name(const ColumnSpec& spec) {
  return spec.dimension == Dimension::none ? std::string(spec.base)
                                           : std::string(spec.base) + "_" + std::string(si_suffix(spec.dimension));
}

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  return s.substr(first, s.find_last_not_of(" \t") - first + 1);
}

// A cell quoted in a message: one line, and short even when the input is hostile.
std::string quoted_cell(std::string_view cell, std::size_t limit = 40) {
  std::string out = "'";
  for (char c : cell.substr(0, limit)) out.push_back(static_cast<unsigned char>(c) < 0x20 ? ' ' : c);
  out += cell.size() > limit ? "...'" : "'";
  return out;
}

std::optional<double> parse_number(std::string_view cell) {
  cell = trim(cell);
  if (!cell.empty() && cell.front() == '+') cell.remove_prefix(1);
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), value);
  if (cell.empty() || ec != std::errc() || ptr != cell.data() + cell.size() || !std::isfinite(value)) return std::nullopt;
  return value;
}

std::optional<std::uint32_t> parse_id(std::string_view cell) {
  cell = trim(cell);
  std::uint64_t value = 0;
  const auto [ptr, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), value);
  if (cell.empty() || ec != std::errc() || ptr != cell.data() + cell.size() ||
      value > std::numeric_limits<std::uint32_t>::max())
    return std::nullopt;
  return static_cast<std::uint32_t>(value);
}

char detect_separator(std::string_view header) {
  for (char c : {',', '\t', ';'})
    if (header.find(c) != std::string_view::npos) return c;
  return ',';
}

// Turns lines into a Packing; the same for a streamed file and for text in memory.
class PackingParser {
 public:
  PackingParser(std::string source, const PackingDefaults& defaults, std::uintmax_t total_bytes, std::size_t max_rows)
      : defaults_(defaults), total_bytes_(total_bytes), max_rows_(max_rows) {
    packing_.source = std::move(source);
  }

  void line(std::string_view text, std::size_t number) {
    const std::string_view content = trim(text);
    if (content.empty() || content.front() == '#') return;
    if (!have_header_) {
      header(content, number);
    } else {
      row(content, number);
    }
  }

  Packing finish() {
    const std::string& src = packing_.source;
    if (!have_header_) throw InputError(src + ": empty file, expected a header line with x_m,y_m,z_m,r_m");
    if (packing_.size() == 0)
      throw InputError(fmt::format("{}:{}: no pebbles: the header has no rows after it", src, header_line_));
    if (id_cell_) check_unique_ids();
    return std::move(packing_);
  }

 private:
  [[noreturn]] void fail(std::size_t line, const std::string& message) const {
    throw InputError(fmt::format("{}:{}: {}", packing_.source, line, message));
  }

  void header(std::string_view content, std::size_t number) {
    // Spreadsheets save CSV with a UTF-8 byte-order mark; it is not part of the first column's name.
    if (content.substr(0, 3) == "\xEF\xBB\xBF") content.remove_prefix(3);
    have_header_ = true;
    header_line_ = number;
    separator_ = detect_separator(content);
    const auto& specs = column_specs();
    std::vector<std::optional<std::string>> seen(specs.size());  // the name each spec was given as
    bool seen_id = false;
    units_.resize(specs.size());
    std::size_t cell = 0;
    for (std::string_view rest = content;; ++cell) {
      const auto cut = rest.find(separator_);
      std::string_view name = trim(rest.substr(0, cut));
      if (name.size() >= 2 && name.front() == '"' && name.back() == '"') name = name.substr(1, name.size() - 2);
      bind(name, cell, number, seen, seen_id);
      if (cut == std::string_view::npos) break;
      rest.remove_prefix(cut + 1);
    }
    cells_ = cell + 1;
    for (std::size_t s = 0; s < specs.size(); ++s) {
      if (seen[s]) {
        packing_.columns.push_back(canonical_name(specs[s]));
      } else if (specs[s].required) {
        fail(number, fmt::format("missing column {} (write {}); header has: {}", specs[s].base,
                                 spellings(specs[s].base, specs[s].dimension), quoted_cell(content, 200)));
      }
    }
    if (seen_id) packing_.columns.insert(packing_.columns.begin(), "id");
    values_.resize(specs.size());
    present_.resize(specs.size());
    for (std::size_t s = 0; s < specs.size(); ++s) present_[s] = seen[s].has_value();
  }

  void bind(std::string_view name, std::size_t cell, std::size_t line, std::vector<std::optional<std::string>>& seen,
            bool& seen_id) {
    const auto& specs = column_specs();
    if (name.empty()) fail(line, fmt::format("empty column name in header (column {})", cell + 1));
    if (name == "id") {
      if (seen_id) fail(line, "column 'id' appears twice");
      seen_id = true;
      id_cell_ = cell;
      slots_.push_back(-1);
      return;
    }
    for (std::size_t s = 0; s < specs.size(); ++s) {
      const ColumnSpec& spec = specs[s];
      std::optional<Unit> unit;
      if (spec.dimension == Dimension::none) {
        if (name == spec.base) unit = Unit{"", 0};
      } else if (name.size() > spec.base.size() + 1 && name.substr(0, spec.base.size()) == spec.base &&
                 name[spec.base.size()] == '_') {
        unit = find_unit(spec.dimension, name.substr(spec.base.size() + 1));
      }
      if (!unit) continue;
      if (seen[s]) fail(line, fmt::format("column '{}' repeats '{}'", name, *seen[s]));
      seen[s] = std::string(name);
      units_[s] = *unit;
      slots_.push_back(static_cast<int>(s));
      return;
    }
    std::vector<std::string> candidates{"id"};
    for (const auto& spec : specs)
      for (const auto& unit : units_of(spec.dimension)) candidates.push_back(std::string(spec.base) + "_" + std::string(unit.suffix));
    candidates.emplace_back("poisson_ratio");
    if (auto guess = closest_match(name, candidates))
      fail(line, fmt::format("unknown column {}; did you mean '{}'?", quoted_cell(name), *guess));
    std::string known = "id";
    for (const auto& spec : specs) {
      known += ',';
      known += canonical_name(spec);
    }
    fail(line, fmt::format("unknown column {}; known columns: {}", quoted_cell(name), known));
  }

  void row(std::string_view content, std::size_t number) {
    if (packing_.size() >= max_rows_) fail(number, fmt::format("more than {} pebbles (the limit)", max_rows_));
    const std::size_t found = static_cast<std::size_t>(std::count(content.begin(), content.end(), separator_)) + 1;
    if (found != cells_) fail(number, fmt::format("expected {} cells, found {}", cells_, found));
    if (packing_.size() == 0) reserve(content.size() + 1);

    const auto& specs = column_specs();
    std::uint32_t id = static_cast<std::uint32_t>(packing_.size());
    std::string_view rest = content;
    for (std::size_t cell = 0; cell < cells_; ++cell) {
      const auto cut = rest.find(separator_);
      const std::string_view text = rest.substr(0, cut);
      rest.remove_prefix(cut == std::string_view::npos ? rest.size() : cut + 1);
      const int slot = slots_[cell];
      if (slot < 0) {
        auto parsed = parse_id(text);
        if (!parsed)
          fail(number, fmt::format("column 'id': expected an integer id in [0, 4294967295], got {}", quoted_cell(text)));
        id = *parsed;
        continue;
      }
      const auto s = static_cast<std::size_t>(slot);
      const ColumnSpec& spec = specs[s];
      auto parsed = parse_number(text);
      if (!parsed)
        fail(number, fmt::format("column '{}': expected a finite number, got {}", header_name(s), quoted_cell(text)));
      const double si = units_[s].to_si(*parsed);
      if (!std::isfinite(si))
        fail(number, fmt::format("column '{}': expected a finite number, got {}", header_name(s), *parsed));
      if (!spec.range.contains(si))
        fail(number, fmt::format("column '{}': expected {} {}, got {}", header_name(s), spec.what,
                                 spec.range.describe(), *parsed));
      values_[s] = si;
    }
    for (std::size_t s = 0; s < specs.size(); ++s) (packing_.*(specs[s].field)).push_back(present_[s] ? values_[s] : fallback(s));
    packing_.id.push_back(id);
    if (id_cell_) lines_.push_back(number);
  }

  // The column as the file names it, for messages.
  std::string header_name(std::size_t s) const {
    const ColumnSpec& spec = column_specs()[s];
    if (spec.dimension == Dimension::none) return std::string(spec.base);
    return fmt::format("{}_{}", spec.base, units_[s].suffix);
  }

  double fallback(std::size_t s) const {
    const auto field = column_specs()[s].field;
    if (field == &Packing::density) return defaults_.density_kg_m3;
    if (field == &Packing::youngs_modulus) return defaults_.E_Pa;
    if (field == &Packing::poisson_ratio) return defaults_.poisson_ratio;
    if (field == &Packing::crush_energy) return defaults_.crush_energy_J;
    return 0.0;  // velocities
  }

  // Reserves for the rows the file can hold at the first row's length, never above the cap, so a
  // huge claim costs nothing until the rows are really there.
  void reserve(std::size_t first_row_bytes) {
    const std::uintmax_t estimate = total_bytes_ / std::max<std::size_t>(first_row_bytes, 1) + 1;
    const std::size_t rows = static_cast<std::size_t>(std::min<std::uintmax_t>(estimate, max_rows_));
    for (const auto& spec : column_specs()) (packing_.*(spec.field)).reserve(rows);
    packing_.id.reserve(rows);
    if (id_cell_) lines_.reserve(rows);
  }

  void check_unique_ids() const {
    std::vector<std::pair<std::uint32_t, std::uint32_t>> order(packing_.size());  // (id, row)
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = {packing_.id[i], static_cast<std::uint32_t>(i)};
    std::sort(order.begin(), order.end());
    for (std::size_t k = 1; k < order.size(); ++k)
      if (order[k].first == order[k - 1].first)
        fail(lines_[order[k].second],
             fmt::format("duplicate id {} (also on line {})", order[k].first, lines_[order[k - 1].second]));
  }

  PackingDefaults defaults_;
  std::uintmax_t total_bytes_;
  std::size_t max_rows_;
  Packing packing_;
  bool have_header_ = false;
  std::size_t header_line_ = 0;
  char separator_ = ',';
  std::size_t cells_ = 0;
  std::vector<int> slots_;  // per cell: index into column_specs(), or -1 for id
  std::vector<Unit> units_;  // per spec: the unit its column was written in
  std::optional<std::size_t> id_cell_;
  std::vector<double> values_;      // per spec: this row's value in SI
  std::vector<bool> present_;       // per spec: whether the file has its column
  std::vector<std::size_t> lines_;  // per row, kept only for the duplicate-id message
};

void append_number(std::string& out, double value) {
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);  // shortest round trip
  if (ec == std::errc()) out.append(std::string_view(buffer, static_cast<std::size_t>(end - buffer)));
}

}  // namespace

bool Packing::has(std::string_view column) const {
  return std::find(columns.begin(), columns.end(), column) != columns.end();
}

PackingDefaults packing_defaults(const scenario::RunConfig& config) {
  return {config.material.density_kg_m3, config.modulus.E_Pa, config.material.poisson_ratio, 0.0};
}

void write_packing_csv(const std::filesystem::path& path, const dem::ParticleStore& store) {
  std::vector<std::uint32_t> order(store.size());
  std::iota(order.begin(), order.end(), 0u);
  write_packing_csv(path, store, order);
}

void write_packing_csv(const std::filesystem::path& path, const dem::ParticleStore& store,
                       const std::vector<std::uint32_t>& order) {
  const std::size_t n = store.size();
  const auto columns = {&store.x, &store.y, &store.z, &store.radius, &store.density, &store.youngs_modulus,
                        &store.poisson_ratio, &store.crush_energy, &store.vx, &store.vy, &store.vz, &store.wx,
                        &store.wy, &store.wz};
  for (const auto* v : columns)
    if (v->size() < n) throw std::logic_error("write_packing_csv: particle store arrays shorter than its size");
  for (const std::uint32_t i : order)
    if (i >= n) throw std::logic_error("write_packing_csv: an order entry past the store's pebbles");
  AtomicFile file(path);
  std::string out = "id";
  for (const auto& spec : column_specs()) {
    out += ',';
    out += canonical_name(spec);
  }
  out += '\n';
  for (const std::uint32_t i : order) {
    out += std::to_string(store.id[i]);
    for (const auto* v : columns) {
      out += ',';
      append_number(out, (*v)[i]);
    }
    out += '\n';
    if (out.size() > (std::size_t{1} << 20)) {
      file.stream().write(out.data(), static_cast<std::streamsize>(out.size()));
      out.clear();
    }
  }
  file.stream().write(out.data(), static_cast<std::streamsize>(out.size()));
  file.commit();
}

Packing read_packing_csv(const std::filesystem::path& path, const PackingDefaults& defaults, std::size_t max_rows) {
  LineReader reader(path);
  PackingParser parser(path.string(), defaults, reader.file_size(), max_rows);
  std::string_view line;
  while (reader.next(line)) parser.line(line, reader.line_number());
  return parser.finish();
}

Packing parse_packing_csv(std::string_view text, std::string source, const PackingDefaults& defaults,
                          std::size_t max_rows) {
  PackingParser parser(source, defaults, text.size(), max_rows);
  std::size_t number = 0;
  while (!text.empty()) {
    const auto end = text.find('\n');
    std::string_view line = text.substr(0, end);
    text.remove_prefix(end == std::string_view::npos ? text.size() : end + 1);
    ++number;
    if (line.size() > kMaxLineBytes)
      throw InputError(fmt::format("{}:{}: line longer than {} bytes", source, number, kMaxLineBytes));
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    parser.line(line, number);
  }
  return parser.finish();
}

void add_to_store(const Packing& packing, dem::ParticleStore& store) { add_to_store(packing, store, 0, packing.size()); }

void add_to_store(const Packing& packing, dem::ParticleStore& store, std::size_t begin, std::size_t end) {
  if (store.extended_size() != store.size()) throw std::logic_error("add_to_store: the store already has ghosts");
  end = std::min(end, packing.size());
  store.reserve(store.size() + (end > begin ? end - begin : 0));
  for (std::size_t k = begin; k < end; ++k) {
    const std::size_t i = store.add({packing.x[k], packing.y[k], packing.z[k]}, packing.radius[k], packing.density[k],
                                    packing.youngs_modulus[k], packing.poisson_ratio[k], packing.crush_energy[k]);
    store.id[i] = packing.id[k];
    store.vx[i] = packing.vx[k], store.vy[i] = packing.vy[k], store.vz[i] = packing.vz[k];
    store.wx[i] = packing.wx[k], store.wy[i] = packing.wy[k], store.wz[i] = packing.wz[k];
  }
}

}  // namespace pebbledem::io
