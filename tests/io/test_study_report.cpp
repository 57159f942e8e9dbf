// The study report's replicate section: with [study] replicates > 1 the report gives, per bed, the
// mean and sample sd over the packing seeds, and says whether paired beds differ beyond the
// standard error of the difference of the seed means. Hand-made results with known statistics:
// A.1 strains 0.70/0.72/0.74 % (mean 0.72, sd 0.02), B.1 1.40/1.50/1.60 % (mean 1.50, sd 0.10),
// so the strain difference -0.78 % has se sqrt(0.02^2/3 + 0.10^2/3) = 0.0589 and is resolved;
// crushed 0.10/0.30/0.20 % against 0.25/0.15/0.35 % differ by -0.05 % with se 0.0816: not resolved.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "io/study_report.h"
#include "scratch_dir.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace io_study_report_test {

using namespace pebbledem;

namespace {

scenario::StudyBedResult bed(const std::string& label, const std::string& set, std::uint64_t seed, double strain_percent,
                             double crushed_percent) {
  scenario::StudyBedResult r;
  r.label = label, r.set = set, r.parameters = set == "A" ? "E 90 GPa" : "kappa-distributed";
  r.seed = seed, r.pebbles = 100, r.packing_fraction_bulk = 0.63;
  r.strain_at_peak = strain_percent / 100, r.residual_strain = 0.0001;
  r.mean_contact_force_N = 1, r.max_contact_force_N = 5, r.realised_mean_E_Pa = set == "A" ? 90e9 : 45e9;
  r.crush.pebbles = 100, r.crush.draws = 200, r.crush.mean_crushed_percent = crushed_percent, r.crush.sd_crushed_percent = 0.05;
  r.contact_forces_N = {0.5, 1.0, 1.5};
  r.stress_strain = {{0.0, 0.0}, {strain_percent / 100, 6e6}};
  return r;
}

std::string read(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(StudyReport, ReplicatesGiveSeedSpreadAndResolvedDifferences) {
  const auto dir = io_test::scratch("study_report_replicates");
  scenario::StudyConfig study;
  study.source = "test.toml", study.title = "replicates", study.replicates = 3;
  study.paper_strain_set_A_percent = 1.9, study.paper_strain_set_B_percent = 2.6;
  const std::vector<scenario::StudyBedResult> results{bed("A.1", "A", 1, 0.70, 0.10), bed("A.1", "A", 2, 0.72, 0.30),
                                                      bed("A.1", "A", 3, 0.74, 0.20), bed("B.1", "B", 1, 1.40, 0.25),
                                                      bed("B.1", "B", 2, 1.50, 0.15), bed("B.1", "B", 3, 1.60, 0.35)};
  io::write_study_outputs(dir, study, scenario::StudyOptions{}, results, 1.0);
  const std::string md = read(dir / "report.md");
  EXPECT_NE(md.find("## Replicate beds: packing variability"), std::string::npos);
  EXPECT_NE(md.find("| A.1 | 3 | 0.720 +- 0.020 | 0.200 +- 0.100 | 0.050 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| B.1 | 3 | 1.500 +- 0.100 | 0.250 +- 0.100 | 0.050 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| A.1 - B.1 | -0.780 (0.059) | yes (> 2 se) | -0.050 (0.082) | no |"), std::string::npos) << md;
}

TEST(StudyReport, SingleReplicatePointsToTheSetting) {
  const auto dir = io_test::scratch("study_report_single");
  scenario::StudyConfig study;
  study.source = "test.toml", study.replicates = 1;
  io::write_study_outputs(dir, study, scenario::StudyOptions{}, {bed("A.1", "A", 1, 0.7, 0.1), bed("B.1", "B", 1, 1.4, 0.3)}, 1.0);
  const std::string md = read(dir / "report.md");
  EXPECT_EQ(md.find("## Replicate beds"), std::string::npos);
  EXPECT_NE(md.find("needs replicate beds (`[study] replicates`)"), std::string::npos);
}

}  // namespace io_study_report_test
}  // namespace
