#include "crushtest/fit_plots.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "crushtest/hertz_fit.h"
#include "io/gnuplot.h"

namespace pebbledem::crushtest {
namespace {
constexpr std::size_t kMaxPlottedSamples = 250;  // per curve: enough for the eye, light for gnuplot
}

std::string curves_plot_script(const BatchFit& batch, const std::vector<const CrushCurve*>& curves) {
  // One data block index per pebble: measured (decimated, from the start of the load, so a seating
  // phase before the Hertz contact shows at negative travel) and model, travel from the contact in um.
  std::string measured, model;
  for (std::size_t k = 0; k < batch.fitted.size(); ++k) {
    const PebbleFit& p = batch.fitted[k];
    const CrushCurve& c = *curves[k];
    const std::size_t first = p.landmarks.load_start, last = p.landmarks.crush;
    const std::size_t stride = std::max<std::size_t>(1, (last - first + 1) / kMaxPlottedSamples);
    for (std::size_t i = first; i <= last; i += stride)
      measured += fmt::format("{:.5g} {:.5g}\n", (c.travel_m[i] - p.contact_offset_m) * 1e6, c.force_N[i]);
    measured += fmt::format("{:.5g} {:.5g}\n\n\n", (c.travel_m[last] - p.contact_offset_m) * 1e6, c.force_N[last]);
    const double A = p.E_star_Pa * std::sqrt(p.diameter_m) / 3.0;
    for (int j = 0; j <= 60; ++j) {
      const double u = p.crush_travel_m * j / 60.0;
      model += fmt::format("{:.5g} {:.5g}\n", u * 1e6, A * u * std::sqrt(std::max(0.0, u)));
    }
    model += "\n\n";
  }
  const std::size_t n = batch.fitted.size();
  return io::gnuplot_data_block("measured", measured) + io::gnuplot_data_block("model", model) +
         fmt::format(
             "set title 'Measured crush curves (solid) and fitted Hertz curves, Eq. 2 (dashed)'\n"
             "set xlabel 'travel from contact s - s0 (um)'\nset ylabel 'force (N)'\nset key off\nset grid\n"
             "set yrange [0:*]\n"
             "plot for [i=0:{0}] $measured index i with lines lw 1.2 lc i+1, \\\n"
             "     for [i=0:{0}] $model index i with lines dt 2 lw 1.2 lc i+1\n",
             n - 1);
}

std::string histogram_plot_script(const std::vector<double>& values, const DistributionSummary& summary, const std::string& axis_label,
                                  double display_scale) {
  // Density histogram: as many bins as the square root of the count (at least 5), the Weibull
  // density on the same axis.
  const double lo = summary.min * display_scale, hi = summary.max * display_scale;
  const int bins = std::max(5, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(values.size())))));
  const double width = hi > lo ? (hi - lo) / bins : std::max(1e-12, std::fabs(lo) * 0.1);
  std::vector<int> counts(static_cast<std::size_t>(bins), 0);
  for (double v : values) {
    const int b = std::clamp(static_cast<int>((v * display_scale - lo) / width), 0, bins - 1);
    ++counts[static_cast<std::size_t>(b)];
  }
  std::string histogram, density;
  for (int b = 0; b < bins; ++b)
    histogram += fmt::format("{:.6g} {:.6g}\n", lo + (b + 0.5) * width,
                             counts[static_cast<std::size_t>(b)] / (static_cast<double>(values.size()) * width));
  std::string title = "Distribution";
  if (summary.weibull) {
    const auto& law = summary.weibull->distribution;
    const double top = std::max(hi + width, law.quantile(0.999) * display_scale);
    for (int j = 0; j <= 200; ++j) {
      const double x = top * j / 200.0;
      density += fmt::format("{:.6g} {:.6g}\n", x, law.pdf(x / display_scale) / display_scale);
    }
    title = fmt::format("n = {}, Weibull shape {:.2f}, scale {:.4g}, KS p = {:.2f}", summary.n, law.shape, law.scale * display_scale,
                        summary.ks ? summary.ks->p_value : 0.0);
  }
  std::string script = io::gnuplot_data_block("histogram", histogram);
  if (!density.empty()) script += io::gnuplot_data_block("density", density);
  script += fmt::format(
      "set title '{}'\nset xlabel '{}'\nset ylabel 'probability density'\nset grid\nset key top right\n"
      "set style fill solid 0.5 border -1\nset boxwidth {:.6g}\nset xrange [0:*]\nset yrange [0:*]\n"
      "plot $histogram using 1:2 with boxes lc rgb '#4477aa' title 'pebbles'{}\n",
      title, axis_label, width, density.empty() ? "" : ", $density using 1:2 with lines lw 2 lc rgb '#cc3311' title 'Weibull fit'");
  return script;
}

std::vector<std::string> write_fit_plots(const std::filesystem::path& dir, const BatchFit& batch, const BatchStatistics& statistics,
                                         const std::vector<const CrushCurve*>& curves) {
  std::vector<std::string> written;
  if (batch.fitted.empty()) return written;
  if (io::render_png(dir / "curves.png", curves_plot_script(batch, curves))) written.push_back("curves.png");
  std::vector<double> kappa, energy;
  for (std::size_t i : statistics.included) {
    kappa.push_back(batch.fitted[i].kappa);
    if (batch.fitted[i].strain_energy_J > 0.0) energy.push_back(batch.fitted[i].strain_energy_J);
  }
  if (!kappa.empty() &&
      io::render_png(dir / "kappa_histogram.png", histogram_plot_script(kappa, statistics.kappa, "kappa = E_pebble / E_bulk", 1.0)))
    written.push_back("kappa_histogram.png");
  if (!energy.empty() && io::render_png(dir / "strain_energy_histogram.png",
                                        histogram_plot_script(energy, statistics.strain_energy_J, "strain energy to crush W (mJ)", 1e3)))
    written.push_back("strain_energy_histogram.png");
  return written;
}

}  // namespace pebbledem::crushtest
