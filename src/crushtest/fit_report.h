#pragma once
// What `pebbledem fit` writes: pebbles.csv (one row per fitted pebble), summary.json (settings,
// batch statistics, pebbles skipped and left out) and the short summary on stdout.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "crushtest/batch_fit.h"
#include "crushtest/batch_statistics.h"

namespace pebbledem::crushtest {

struct FitRun {
  std::string input;                  // the DATA argument
  AnalysisSettings settings;
  bool anvil_assumed = true;          // no --anvil-E-GPa/--anvil-nu given: the default was used
  bool exclude_flagged = false;
  int classes = 10;
  std::vector<std::string> notes;     // from the reader
  std::vector<std::pair<std::string, double>> timings_s;  // wall time of each stage, for summary.json
};

std::string method_name(FitMethod method);
std::string anvil_description(const FitRun& run);

// Columns: pebble, diameter_mm, contact_offset_mm, kappa, E_GPa, r2, crush_force_N,
// crush_travel_mm, strain_energy_J, bed_critical_force_N, flags, then the diagnostics
// exponent_n, seating_fraction, samples, in_statistics.
std::string pebbles_csv(const BatchFit& batch, const BatchStatistics& statistics);

nlohmann::json summary_json(const BatchFit& batch, const BatchStatistics& statistics, const FitRun& run);

std::string console_summary(const BatchFit& batch, const BatchStatistics& statistics, const FitRun& run);

}  // namespace pebbledem::crushtest
