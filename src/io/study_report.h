#pragma once
// The study's outputs: table1.csv and table1.md (the paper's Table 1 with our columns),
// fig4_stress_strain.png, fig5_contact_force_pdf.png, report.md (ours beside the paper's, and why
// they differ) and summary.json.
#include <filesystem>
#include <vector>

#include "scenario/study.h"

namespace pebbledem::io {

void write_study_outputs(const std::filesystem::path& dir, const scenario::StudyConfig& study,
                         const scenario::StudyOptions& options, const std::vector<scenario::StudyBedResult>& results,
                         double wall_time_s);

// Probability density of the values on `bins` equal bins over [0, upper): (bin centre, density).
std::vector<std::pair<double, double>> probability_density(const std::vector<double>& values, double upper, std::size_t bins);

}  // namespace pebbledem::io
