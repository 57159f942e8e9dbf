#include "io/study_report.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "io/atomic_file.h"
#include "io/gnuplot.h"
#include "io/table_reader.h"

namespace pebbledem::io {
namespace fs = std::filesystem;
using scenario::StudyBedResult;

std::vector<std::pair<double, double>> probability_density(const std::vector<double>& values, double upper, std::size_t bins) {
  std::vector<std::pair<double, double>> pdf;
  if (values.empty() || !(upper > 0) || bins == 0) return pdf;
  const double width = upper / static_cast<double>(bins);
  std::vector<double> counts(bins, 0.0);
  for (double v : values) {
    const auto b = static_cast<std::size_t>(v / width);
    if (b < bins) counts[b] += 1.0;
  }
  for (std::size_t b = 0; b < bins; ++b)
    pdf.emplace_back((static_cast<double>(b) + 0.5) * width, counts[b] / (static_cast<double>(values.size()) * width));
  return pdf;
}

namespace {

std::string paper_crush(const StudyBedResult& r) {
  return r.paper_crushed_percent >= 0 ? fmt::format("{:.1f}", r.paper_crushed_percent) : "";
}

void write_table(const fs::path& dir, const std::vector<StudyBedResult>& results) {
  std::string csv =
      "bed,set,parameters,seed,pebbles,packing_fraction,mean_E_GPa,strain_at_peak_percent,residual_strain_percent,"
      "mean_contact_force_N,max_contact_force_N,crushed_percent_mean,crushed_percent_sd,crush_draws,"
      "lab_energy_per_contact,paper_crushed_percent\n";
  std::string md =
      "| Bed | Parameters | Packing fraction | Strain at peak [%] | Residual strain [%] | Mean / max contact force at peak [N] | "
      "Predicted crushed [%] (mean +- sd) | Paper [%] |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : results) {
    const char* convention = r.crush.convention == physics::LabEnergyPerContact::half ? "half" : "total";
    csv += fmt::format("{},{},\"{}\",{},{},{:.4f},{:.2f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{},{},{}\n", r.label, r.set,
                       r.parameters, r.seed, r.pebbles, r.packing_fraction_bulk, r.realised_mean_E_Pa / 1e9,
                       100 * r.strain_at_peak, 100 * r.residual_strain, r.mean_contact_force_N, r.max_contact_force_N,
                       r.crush.mean_crushed_percent, r.crush.sd_crushed_percent, r.crush.draws, convention, paper_crush(r));
    md += fmt::format("| {} | {} | {:.3f} | {:.2f} | {:.2f} | {:.2f} / {:.1f} | {:.2f} +- {:.2f} | {} |\n", r.label, r.parameters,
                      r.packing_fraction_bulk, 100 * r.strain_at_peak, 100 * r.residual_strain, r.mean_contact_force_N,
                      r.max_contact_force_N, r.crush.mean_crushed_percent, r.crush.sd_crushed_percent, paper_crush(r));
  }
  write_file_atomically(dir / "table1.csv", csv);
  write_file_atomically(dir / "table1.md", md);
}

void plot_stress_strain(const fs::path& dir, const std::vector<StudyBedResult>& results) {
  std::string script, plots;
  for (std::size_t b = 0; b < results.size(); ++b) {
    std::string rows;
    const auto& curve = results[b].stress_strain;
    const std::size_t stride = std::max<std::size_t>(1, curve.size() / 60);  // markers stay readable
    for (std::size_t k = 0; k < curve.size(); k += stride) rows += fmt::format("{} {}\n", 100 * curve[k].first, curve[k].second / 1e6);
    script += gnuplot_data_block(fmt::format("bed{}", b), rows);
    // As the paper's Fig. 4: squares for set A (constant E), circles for set B (distributed E).
    const bool set_a = results[b].set == "A";
    plots += fmt::format("{}$bed{} using 1:2 with linespoints pt {} ps 0.8 lc {} title '{} ({})'", plots.empty() ? "" : ", ", b,
                         set_a ? 4 : 6, b + 1, results[b].label, results[b].parameters);
  }
  script += "set xlabel 'strain [%]'\nset ylabel 'platen stress [MPa]'\nset grid\nset key top left\nplot " + plots + "\n";
  render_png(dir / "fig4_stress_strain.png", script);
}

void plot_contact_force_pdf(const fs::path& dir, const std::vector<StudyBedResult>& results) {
  double upper = 0;
  for (const auto& r : results)
    for (double f : r.contact_forces_N) upper = std::max(upper, f);
  upper = std::ceil(upper * 1.01 + 1e-9);
  std::string script, plots;
  for (std::size_t b = 0; b < results.size(); ++b) {
    std::string rows;
    for (const auto& [f, density] : probability_density(results[b].contact_forces_N, upper, 40))
      if (density > 0) rows += fmt::format("{} {}\n", f, density);
    script += gnuplot_data_block(fmt::format("pdf{}", b), rows);
    plots += fmt::format("{}$pdf{} using 1:2 with linespoints pt {} ps 0.8 lc {} title '{}'", plots.empty() ? "" : ", ", b,
                         results[b].set == "A" ? 4 : 6, b + 1, results[b].label);
  }
  script += "set xlabel 'pebble-pebble normal contact force at peak stress [N]'\nset ylabel 'probability density [1/N]'\n"
            "set logscale y\nset grid\nset key top right\nplot " + plots + "\n";
  render_png(dir / "fig5_contact_force_pdf.png", script);
}

double set_mean(const std::vector<StudyBedResult>& results, const std::string& set, double StudyBedResult::*field) {
  double sum = 0;
  int n = 0;
  for (const auto& r : results)
    if (r.set == set) sum += r.*field, ++n;
  return n ? sum / n : NAN;
}

// A bed's replicates (the same config on packing seeds seed, seed + 1, ...): means and sample
// standard deviations over the seeds, so that packing variability is measured, not guessed.
struct ReplicateStats {
  std::string set;
  std::vector<std::uint64_t> seeds;
  std::vector<double> strain, crushed, draw_sd;
};

double mean_of(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? NAN : s / static_cast<double>(v.size());
}

double sd_of(const std::vector<double>& v) {
  if (v.size() < 2) return NAN;
  const double m = mean_of(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

std::string replicate_section(const std::vector<StudyBedResult>& results) {
  std::map<std::string, ReplicateStats> by_label;
  std::vector<std::string> order;
  for (const auto& r : results) {
    auto [it, fresh] = by_label.try_emplace(r.label);
    if (fresh) order.push_back(r.label);
    it->second.set = r.set;
    it->second.seeds.push_back(r.seed);
    it->second.strain.push_back(100 * r.strain_at_peak);
    it->second.crushed.push_back(r.crush.mean_crushed_percent);
    it->second.draw_sd.push_back(r.crush.sd_crushed_percent);
  }
  std::string md = "## Replicate beds: packing variability\n\n"
                   "Each bed was packed and loaded on several packing seeds. Spread over the seeds (sample sd) against the "
                   "spread of the W draws on one packing:\n\n"
                   "| Bed | seeds | strain at peak [%] mean +- sd over seeds | predicted crushed [%] mean +- sd over seeds | "
                   "sd over the W draws (mean) [%] |\n|---|---|---|---|---|\n";
  for (const auto& label : order) {
    const auto& s = by_label[label];
    md += fmt::format("| {} | {} | {:.3f} +- {:.3f} | {:.3f} +- {:.3f} | {:.3f} |\n", label, s.seeds.size(), mean_of(s.strain),
                      sd_of(s.strain), mean_of(s.crushed), sd_of(s.crushed), mean_of(s.draw_sd));
  }
  md += "\nDifferences between the paired beds, against the standard error of the difference of the seed means "
        "(se = sqrt(sd_a^2/n_a + sd_b^2/n_b), packing and strength variability together):\n\n"
        "| Pair | strain difference [%] (se) | resolved? | crushed difference [%] (se) | resolved? |\n|---|---|---|---|---|\n";
  const auto se = [](const ReplicateStats& a, const ReplicateStats& b, const std::vector<double> ReplicateStats::*field) {
    const auto& va = a.*field;
    const auto& vb = b.*field;
    return std::sqrt(sd_of(va) * sd_of(va) / static_cast<double>(va.size()) + sd_of(vb) * sd_of(vb) / static_cast<double>(vb.size()));
  };
  for (const auto& [a, b] : std::vector<std::pair<std::string, std::string>>{{"A.1", "B.1"}, {"A.2", "B.2"}, {"A.3", "B.3"}}) {
    if (!by_label.count(a) || !by_label.count(b)) continue;
    const auto& ra = by_label[a];
    const auto& rb = by_label[b];
    const double ds = mean_of(ra.strain) - mean_of(rb.strain), dc = mean_of(ra.crushed) - mean_of(rb.crushed);
    const double ss = se(ra, rb, &ReplicateStats::strain), sc = se(ra, rb, &ReplicateStats::crushed);
    md += fmt::format("| {} - {} | {:+.3f} ({:.3f}) | {} | {:+.3f} ({:.3f}) | {} |\n", a, b, ds, ss,
                      std::fabs(ds) > 2 * ss ? "yes (> 2 se)" : "no", dc, sc, std::fabs(dc) > 2 * sc ? "yes (> 2 se)" : "no");
  }
  return md + "\n";
}

void write_report(const fs::path& dir, const scenario::StudyConfig& study, const scenario::StudyOptions& options,
                  const std::vector<StudyBedResult>& results, double wall_time_s) {
  std::string md = "# " + (study.title.empty() ? std::string("Study") : study.title) + "\n\n";
  const std::size_t pebbles = results.empty() ? 0 : results.front().pebbles;
  md += fmt::format("Study file `{}`; {} beds of {} pebbles{}; {} W draws per bed; wall time {:.0f} s.\n\n", study.source,
                    results.size(), pebbles, options.quick || options.pebbles_override ? " (reduced: same physics, narrower box)" : "",
                    study.draws, wall_time_s);
  md += "## Stress-strain (Fig. 4)\n\n![Fig. 4](fig4_stress_strain.png)\n\n";
  const double strain_a = 100 * set_mean(results, "A", &StudyBedResult::strain_at_peak);
  const double strain_b = 100 * set_mean(results, "B", &StudyBedResult::strain_at_peak);
  md += "| | ours: mean strain at peak [%] | paper [%] |\n|---|---|---|\n";
  md += fmt::format("| set A (constant E) | {:.2f} | {} |\n", strain_a,
                    study.paper_strain_set_A_percent > 0 ? fmt::format("{:.1f}", study.paper_strain_set_A_percent) : "");
  md += fmt::format("| set B (distributed E) | {:.2f} | {} |\n\n", strain_b,
                    study.paper_strain_set_B_percent > 0 ? fmt::format("{:.1f}", study.paper_strain_set_B_percent) : "");
  md += fmt::format("Set B strains {} than set A at peak stress (ratio {:.2f}; the paper's ratio is {:.2f}).\n\n",
                    strain_b > strain_a ? "more" : "LESS", strain_b / strain_a,
                    study.paper_strain_set_B_percent / study.paper_strain_set_A_percent);
  md += "## Contact forces at peak (Fig. 5) and predicted crushing (Table 1)\n\n![Fig. 5](fig5_contact_force_pdf.png)\n\n";
  std::string table = read_text_file(dir / "table1.md");
  md += table + "\n";
  md += "The crushed percentage is the mean +- standard deviation over the W draws on the same peak contacts: it measures "
        "the strength sampling only.";
  md += study.replicates > 1 ? " Packing variability: the replicate beds below.\n\n"
                             : " Packing variability needs replicate beds (`[study] replicates`).\n\n";
  // Whether the A/B differences exceed the draw noise, pair by pair.
  std::map<std::string, const StudyBedResult*> by_label;
  for (const auto& r : results) by_label.try_emplace(r.label, &r);  // with replicates: the first seed
  md += "| Pair | crushed difference [%] | combined sd [%] | resolved by the draws? |\n|---|---|---|---|\n";
  for (const auto& [a, b] : std::vector<std::pair<std::string, std::string>>{{"A.1", "B.1"}, {"A.2", "B.2"}, {"A.3", "B.3"}}) {
    if (!by_label.count(a) || !by_label.count(b)) continue;
    const auto& ra = *by_label[a];
    const auto& rb = *by_label[b];
    const double diff = ra.crush.mean_crushed_percent - rb.crush.mean_crushed_percent;
    const double sd = std::hypot(ra.crush.sd_crushed_percent, rb.crush.sd_crushed_percent);
    md += fmt::format("| {} - {} | {:+.2f} | {:.2f} | {} |\n", a, b, diff, sd, std::fabs(diff) > 2 * sd ? "yes (> 2 sd)" : "no");
  }
  md += "\n";
  if (study.replicates > 1) md += replicate_section(results);
  md += "## Why our numbers differ from the paper's\n\n";
  const double mean_e_b = set_mean(results, "B", &StudyBedResult::realised_mean_E_Pa) / 1e9;
  const double truncated = set_mean(results, "B", &StudyBedResult::truncated_mass);
  md += fmt::format(
      "- **Packing.** Ours: frictionless compaction by shrinking the periodic y extent under a pressure-limited lid "
      "(Van Lew's procedure, physics-notes 5.4), then friction and gravity; bulk packing fraction {:.3f}. The paper "
      "does not give its packing fraction; stress-strain stiffness depends strongly on it (Gan & Kamlah 2010).\n",
      results.empty() ? 0.0 : results.front().packing_fraction_bulk);
  md += "- **Strain origin.** Our strain counts from a seating stress of 5 kPa (lab practice); the paper's origin is not "
        "stated and its curves start with a soft toe. `stress_strain.csv` also has the strain from first contact.\n";
  md += "- **Damping and density.** Viscous damping from e = 0.1 in LIGGGHTS's form, density 2400 kg/m3 (Li4SiO4); Van "
        "Lew's scripts used 3440 kg/m3. Quasi-static runs (inertial number below 1e-3 above seating) make both irrelevant.\n";
  md += fmt::format("- **Set B moduli.** Ten equal-probability classes of a Weibull of E (shape 1.6, mean 49 GPa) truncated "
                    "at kappa = 1: {:.1f} % of the mass removed, realised mean {:.1f} GPa. The paper does not say how it sampled.\n",
                    100 * truncated, mean_e_b);
  md += "- **W convention.** The crush prediction uses `lab_energy_per_contact` as reported in table1.csv (\"total\" is "
        "the paper's; \"half\" lowers every critical force by 2^0.6 = 1.52 and raises the crushed fraction).\n";
  md += "- **Bed size.** The paper's \"height of 20 R\" cannot hold 8,000 pebbles; our beds are about 44 R high.\n";
  md += "- **Crushing, set A against set B.** Eq. 7 gives F_c proportional to E*^(2/5): a soft pebble has a lower "
        "critical force, while the contact forces at a given bed stress are set by the stress and the coordination "
        "(mean force = stress x area / contacts) and barely fall with E. Our set B beds therefore predict as many or more "
        "crushed pebbles than set A (table above), where the paper reports fewer; its Table 1 has no error bars, and "
        "the strength draws alone spread our numbers by the sd shown.\n";
  md += "- **Residual strain.** Our dense frictionless-compacted beds unload almost elastically (small residual strain, "
        "read where unloading crosses the 5 kPa seating stress). The paper's 1.2 % residual strain "
        "points to a looser initial packing that compacts irreversibly; `[pack] target_packing_fraction` and "
        "`method = \"pour\"` give looser beds.\n";
  write_file_atomically(dir / "report.md", md);
}

}  // namespace

void write_study_outputs(const fs::path& dir, const scenario::StudyConfig& study, const scenario::StudyOptions& options,
                         const std::vector<StudyBedResult>& results, double wall_time_s) {
  write_table(dir, results);
  plot_stress_strain(dir, results);
  plot_contact_force_pdf(dir, results);
  write_report(dir, study, options, results, wall_time_s);
  nlohmann::json j;
  j["study"] = study.source;
  j["quick"] = options.quick;
  j["wall_time_s"] = wall_time_s;
  for (const auto& r : results) {
    nlohmann::json b;
    b["bed"] = r.label;
    b["set"] = r.set;
    b["folder"] = r.folder;
    b["pebbles"] = r.pebbles;
    b["strain_at_peak"] = r.strain_at_peak;
    b["residual_strain"] = r.residual_strain;
    b["mean_contact_force_N"] = r.mean_contact_force_N;
    b["max_contact_force_N"] = r.max_contact_force_N;
    b["crushed_percent_mean"] = r.crush.mean_crushed_percent;
    b["crushed_percent_sd"] = r.crush.sd_crushed_percent;
    b["max_inertial_number"] = r.max_inertial_number;
    b["wall_time_s"] = r.wall_time_s;
    b["steps"] = r.steps;
    j["beds"].push_back(b);
  }
  write_file_atomically(dir / "summary.json", j.dump(2) + "\n");
}

}  // namespace pebbledem::io
