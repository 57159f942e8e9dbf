#include "crushtest/fit_report.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <fmt/format.h>

namespace pebbledem::crushtest {
namespace {

using nlohmann::json;

// JSON has no inf/NaN: write null for them.
json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::string csv_number(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : (std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf")); }

// A CSV cell, quoted when it holds a separator or a quote.
std::string csv_cell(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string quoted = "\"";
  for (char c : s) quoted += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

json distribution_json(const DistributionSummary& d, const std::string& class_key = "") {
  json j;
  j["n"] = d.n;
  if (d.n == 0) {
    j["note"] = d.note;
    return j;
  }
  j["mean"] = d.mean;
  j["std"] = d.sd;
  j["median"] = d.median;
  j["min"] = d.min;
  j["max"] = d.max;
  if (d.weibull) {
    j["weibull_shape"] = d.weibull->distribution.shape;
    j["weibull_shape_se"] = d.weibull->shape_se;
    j["weibull_scale"] = d.weibull->distribution.scale;
    j["weibull_scale_se"] = d.weibull->scale_se;
    j["weibull_mean"] = d.weibull->distribution.mean();
    j["weibull_std"] = d.weibull->distribution.sd();
  } else {
    j["weibull_shape"] = nullptr;
    j["weibull_scale"] = nullptr;
    j["note"] = d.note;
  }
  if (d.ks) {
    j["ks_D"] = d.ks->statistic;
    j["ks_p"] = d.ks->p_value;
  }
  if (!d.classes.empty() && !class_key.empty()) {
    json classes = json::array();
    for (const auto& c : d.classes)
      classes.push_back({{"index", c.index}, {"probability", c.probability}, {"lower", number(c.lower)},
                         {"upper", number(c.upper)}, {class_key, c.representative}});
    j["classes"] = classes;
  }
  return j;
}

}  // namespace

std::string method_name(FitMethod method) { return method == FitMethod::scan ? "scan" : "least-squares"; }

std::string anvil_description(const FitRun& run) {
  return fmt::format("E {:g} GPa, nu {:g}{}", run.settings.anvil.E_Pa * 1e-9, run.settings.anvil.poisson_ratio,
                     run.anvil_assumed ? " (assumed: hardened steel, the default; set --anvil-E-GPa and --anvil-nu for your anvils)" : "");
}

std::string pebbles_csv(const BatchFit& batch, const BatchStatistics& statistics) {
  std::set<std::size_t> included(statistics.included.begin(), statistics.included.end());
  std::string out =
      "pebble,diameter_mm,contact_offset_mm,kappa,E_GPa,r2,crush_force_N,crush_travel_mm,strain_energy_J,"
      "bed_critical_force_N,flags,exponent_n,seating_fraction,samples,in_statistics\n";
  for (std::size_t i = 0; i < batch.fitted.size(); ++i) {
    const PebbleFit& p = batch.fitted[i];
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", csv_cell(p.pebble), csv_number(p.diameter_m * 1e3),
                       csv_number(p.contact_offset_m * 1e3), csv_number(p.kappa), csv_number(p.E_pebble_Pa * 1e-9),
                       fmt::format("{:.6f}", p.r2), csv_number(p.crush_force_N), csv_number(p.crush_travel_m * 1e3),
                       csv_number(p.strain_energy_J), csv_number(p.bed_critical_force_N), p.flag_text(),
                       fmt::format("{:.4f}", p.power_law.exponent), fmt::format("{:.4f}", p.seating_fraction), p.samples,
                       included.count(i) ? 1 : 0);
  }
  return out;
}

json summary_json(const BatchFit& batch, const BatchStatistics& statistics, const FitRun& run) {
  const AnalysisSettings& s = run.settings;
  json j;
  j["pebbledem_version"] = PEBBLEDEM_VERSION;
  j["input"] = run.input;
  j["method"] = method_name(s.method);
  j["material"] = {{"name", s.material.name}, {"formula", s.material.formula}, {"E_bulk_GPa", s.material.E_bulk_Pa * 1e-9},
                   {"poisson_ratio", s.material.poisson_ratio}};
  j["anvil"] = {{"E_GPa", s.anvil.E_Pa * 1e-9}, {"poisson_ratio", s.anvil.poisson_ratio}, {"assumed_default", run.anvil_assumed}};
  j["settings"] = {{"drop_fraction", s.landmarks.drop_fraction},
                   {"min_points", s.landmarks.min_points},
                   {"min_r2", s.min_r2},
                   {"exponent_range", {s.min_exponent, s.max_exponent}},
                   {"max_seating_fraction", s.max_seating_fraction},
                   {"force_limit_N", s.force_limit_N ? json(*s.force_limit_N) : json(nullptr)},
                   {"energy_per_contact", s.energy_per_contact == physics::LabEnergyPerContact::half ? "half" : "total"},
                   {"exclude_flagged", run.exclude_flagged},
                   {"classes", run.classes},
                   {"scan_steps", s.scan.steps}};
  j["n_read"] = batch.read;
  j["n_fitted"] = batch.fitted.size();
  j["n_skipped"] = batch.skipped.size();
  j["n"] = statistics.included.size();
  j["n_left_out"] = statistics.left_out.size();
  std::size_t flagged = 0;
  std::map<std::string, std::size_t> flag_counts;
  for (const auto& p : batch.fitted) {
    if (p.flagged()) ++flagged;
    for (const auto& f : p.flags) ++flag_counts[f];
  }
  j["n_flagged"] = flagged;
  j["flag_counts"] = flag_counts;

  j["kappa"] = distribution_json(statistics.kappa, "kappa");
  if (j["kappa"].contains("classes"))
    for (auto& c : j["kappa"]["classes"]) c["E_GPa"] = c["kappa"].get<double>() * s.material.E_bulk_Pa * 1e-9;
  j["E_GPa"] = distribution_json(statistics.E_GPa);
  j["strain_energy_J"] = distribution_json(statistics.strain_energy_J, "strain_energy_J");
  j["crush_force_N"] = distribution_json(statistics.crush_force_N);
  j["bed_critical_force_N"] = distribution_json(statistics.bed_critical_force_N);

  json left_out = json::array();
  for (std::size_t i : statistics.left_out) {
    const PebbleFit& p = batch.fitted[i];
    left_out.push_back({{"pebble", p.pebble}, {"source", p.source}, {"flags", p.flags}, {"kappa", number(p.kappa)}});
  }
  j["left_out"] = left_out;
  json skipped = json::array();
  for (const auto& p : batch.skipped) skipped.push_back({{"pebble", p.pebble}, {"source", p.source}, {"reason", p.reason}});
  j["skipped"] = skipped;
  j["notes"] = run.notes;
  json timings = json::object();
  for (const auto& [stage, seconds] : run.timings_s) timings[stage] = seconds;
  j["timings_s"] = timings;
  return j;
}

std::string console_summary(const BatchFit& batch, const BatchStatistics& statistics, const FitRun& run) {
  const AnalysisSettings& s = run.settings;
  std::string out;
  out += fmt::format("pebbledem fit: {} pebbles read from {}: {} fitted, {} skipped\n", batch.read, run.input, batch.fitted.size(),
                     batch.skipped.size());
  out += fmt::format("material {}: E_bulk {:g} GPa, nu {:g}\n", s.material.name, s.material.E_bulk_Pa * 1e-9, s.material.poisson_ratio);
  out += "anvil: " + anvil_description(run) + "\n";
  out += "method: " + std::string(s.method == FitMethod::scan ? "scan of kappa in (0, 1] against the smoothed curve (the paper's)"
                                                              : "least squares of Eq. 2 with a free contact offset") + "\n";
  const auto& k = statistics.kappa;
  if (k.weibull)
    out += fmt::format("kappa (n {}): mean {:.3f}, sd {:.3f}, median {:.3f}; Weibull shape {:.2f}, scale {:.3f}; KS D {:.3f}, p {:.2f}\n",
                       k.n, k.mean, k.sd, k.median, k.weibull->distribution.shape, k.weibull->distribution.scale, k.ks->statistic,
                       k.ks->p_value);
  else if (k.n > 0)
    out += fmt::format("kappa (n {}): mean {:.3f} ({})\n", k.n, k.mean, k.note);
  if (statistics.E_GPa.n > 0)
    out += fmt::format("E_pebble: mean {:.1f} GPa, median {:.1f} GPa, range {:.1f}-{:.1f} GPa\n", statistics.E_GPa.mean,
                       statistics.E_GPa.median, statistics.E_GPa.min, statistics.E_GPa.max);
  const auto& w = statistics.strain_energy_J;
  if (w.weibull)
    out += fmt::format("strain energy to crush: mean {:.4g} mJ, sd {:.3g} mJ; Weibull shape {:.2f}, scale {:.4g} mJ\n", w.mean * 1e3,
                       w.sd * 1e3, w.weibull->distribution.shape, w.weibull->distribution.scale * 1e3);
  const auto& f = statistics.crush_force_N;
  if (f.n > 0)
    out += fmt::format("crush force: mean {:.3g} N, sd {:.3g} N{}\n", f.mean, f.sd,
                       f.weibull ? fmt::format("; Weibull shape {:.2f}, scale {:.3g} N", f.weibull->distribution.shape,
                                               f.weibull->distribution.scale)
                                 : "");
  const auto& c = statistics.bed_critical_force_N;
  if (c.n > 0) out += fmt::format("bed critical force (Eq. 7, identical pebbles): mean {:.3g} N\n", c.mean);
  std::map<std::string, std::size_t> flag_counts;
  std::size_t flagged = 0;
  for (const auto& p : batch.fitted) {
    flagged += p.flagged() ? 1 : 0;
    for (const auto& flag : p.flags) ++flag_counts[flag];
  }
  std::string counts;
  for (const auto& [flag, count] : flag_counts) counts += (counts.empty() ? "" : ", ") + fmt::format("{} {}", flag, count);
  out += fmt::format("flagged: {}{}; left out of the statistics: {}{}\n", flagged, counts.empty() ? "" : " (" + counts + ")",
                     statistics.left_out.size(), run.exclude_flagged ? " (--exclude-flagged)" : (flagged ? " (use --exclude-flagged to leave flagged pebbles out)" : ""));
  return out;
}

}  // namespace pebbledem::crushtest
