#include "io/study_reader.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <toml++/toml.h>

#include "common/error.h"
#include "io/config_reader.h"
#include "io/table_reader.h"
#include "io/units.h"
#include "scenario/pebble_properties.h"

namespace pebbledem::io {
namespace fs = std::filesystem;

namespace {

std::string where(const std::string& file, const toml::node& node) {
  return file + ":" + std::to_string(node.source().begin.line);
}

void reject_unknown(const std::string& file, const toml::table& table, const std::string& section,
                    const std::vector<std::string>& known) {
  for (const auto& [key, node] : table) {
    const std::string name(key.str());
    if (std::find(known.begin(), known.end(), name) != known.end()) continue;
    std::string message = where(file, node) + ": [" + section + "] unknown key '" + name + "'";
    if (auto guess = closest_match(name, known)) message += "; did you mean '" + *guess + "'?";
    throw InputError(message);
  }
}

double positive_number(const std::string& file, const toml::table& t, const std::string& section, const char* key,
                       double fallback, bool allow_zero = false) {
  const toml::node* node = t.get(key);
  if (!node) return fallback;
  const auto value = node->value<double>();
  if (!value || !std::isfinite(*value) || *value < 0 || (!allow_zero && *value == 0))
    throw InputError(where(file, *node) + ": [" + section + "] " + key + ": expected a " +
                     (allow_zero ? "non-negative" : "positive") + " finite number");
  return *value;
}

std::size_t count(const std::string& file, const toml::table& t, const std::string& section, const char* key,
                  std::size_t fallback, std::int64_t lo, std::int64_t hi) {
  const toml::node* node = t.get(key);
  if (!node) return fallback;
  const auto value = node->value<std::int64_t>();
  if (!value || *value < lo || *value > hi)
    throw InputError(where(file, *node) + ": [" + section + "] " + key + ": expected an integer in [" + std::to_string(lo) +
                     ", " + std::to_string(hi) + "]");
  return static_cast<std::size_t>(*value);
}

std::string text(const std::string& file, const toml::table& t, const std::string& section, const char* key, bool required) {
  const toml::node* node = t.get(key);
  if (!node) {
    if (required) throw InputError(file + ": [" + section + "] missing key '" + key + "'");
    return {};
  }
  const auto value = node->value<std::string>();
  if (!value || value->empty()) throw InputError(where(file, *node) + ": [" + section + "] " + key + ": expected a non-empty string");
  return *value;
}

}  // namespace

scenario::StudyConfig read_study(const fs::path& path) {
  const std::string file = path.string();
  const std::string content = read_text_file(path, std::size_t{1} << 20);
  toml::table root;
  try {
    root = toml::parse(content, file);
  } catch (const toml::parse_error& e) {
    throw InputError(file + ":" + std::to_string(e.source().begin.line) + ":" + std::to_string(e.source().begin.column) +
                     ": " + std::string(e.description()));
  }
  reject_unknown(file, root, "top level", {"study", "paper", "bed"});
  scenario::StudyConfig s;
  s.source = file;
  if (const auto* study = root["study"].as_table()) {
    reject_unknown(file, *study, "study", {"title", "replicates", "draws", "quick_pebbles", "jobs"});
    const toml::node* title = study->get("title");
    if (title) s.title = text(file, *study, "study", "title", false);
    s.replicates = count(file, *study, "study", "replicates", 1, 1, 1000);
    s.draws = count(file, *study, "study", "draws", 200, 1, 1'000'000);
    s.quick_pebbles = count(file, *study, "study", "quick_pebbles", 1000, 50, 50'000'000);
    s.jobs = count(file, *study, "study", "jobs", 0, 0, 1024);
  }
  if (const auto* paper = root["paper"].as_table()) {
    reject_unknown(file, *paper, "paper", {"strain_at_6MPa_set_A_percent", "strain_at_6MPa_set_B_percent"});
    s.paper_strain_set_A_percent = positive_number(file, *paper, "paper", "strain_at_6MPa_set_A_percent", -1);
    s.paper_strain_set_B_percent = positive_number(file, *paper, "paper", "strain_at_6MPa_set_B_percent", -1);
  }
  const auto* beds = root["bed"].as_array();
  if (!beds || beds->empty()) throw InputError(file + ": expected at least one [[bed]] with label, set and config");
  std::set<std::string> labels;
  for (const auto& node : *beds) {
    const auto* bed = node.as_table();
    if (!bed) throw InputError(where(file, node) + ": [[bed]] must be a table");
    reject_unknown(file, *bed, "bed", {"label", "set", "config", "paper_crushed_percent"});
    scenario::StudyBed b;
    b.label = text(file, *bed, "bed", "label", true);
    if (!labels.insert(b.label).second) throw InputError(where(file, node) + ": [[bed]] label '" + b.label + "' appears twice");
    b.set = text(file, *bed, "bed", "set", true);
    const std::string config = text(file, *bed, "bed", "config", true);
    const fs::path config_path = fs::path(config).is_absolute() ? fs::path(config) : path.parent_path() / config;
    std::error_code ec;
    if (!fs::is_regular_file(config_path, ec))
      throw InputError(where(file, *bed->get("config")) + ": [[bed]] '" + b.label + "': config '" + config_path.string() +
                       "' does not exist");
    b.config_path = config_path.string();
    b.config = read_config(config_path);
    // Distributions from fit summaries are read now, so a bad one stops the study before it runs.
    if (b.config.modulus.distribution != scenario::ModulusDistribution::constant) (void)scenario::modulus_distribution(b.config);
    (void)scenario::strength_distribution(b.config.strength, b.config.material.preset);
    b.paper_crushed_percent = positive_number(file, *bed, "bed", "paper_crushed_percent", -1, true);
    s.beds.push_back(std::move(b));
  }
  return s;
}

}  // namespace pebbledem::io
