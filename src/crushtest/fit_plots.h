#pragma once
// The plots of `pebbledem fit`, after the paper's Fig. 2: the measured curves with their fitted
// Hertz curves, and the kappa histogram with the fitted Weibull density (plus the same for the
// strain energy). Rendered through gnuplot; a missing gnuplot costs the PNGs, not the results.
#include <filesystem>
#include <string>
#include <vector>

#include "crushtest/batch_fit.h"
#include "crushtest/batch_statistics.h"

namespace pebbledem::crushtest {

// gnuplot scripts (without terminal lines) for each plot, so that they can be tested without
// gnuplot. `curves` needs the curves themselves, in the order of batch.fitted.
std::string curves_plot_script(const BatchFit& batch, const std::vector<const CrushCurve*>& curves);
std::string histogram_plot_script(const std::vector<double>& values, const DistributionSummary& summary, const std::string& axis_label,
                                  double display_scale);

// Writes curves.png, kappa_histogram.png and strain_energy_histogram.png (each with its .gp script)
// into dir. Returns the names of the PNGs written.
std::vector<std::string> write_fit_plots(const std::filesystem::path& dir, const BatchFit& batch, const BatchStatistics& statistics,
                                         const std::vector<const CrushCurve*>& curves);

}  // namespace pebbledem::crushtest
