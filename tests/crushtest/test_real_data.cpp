// The real Zwick exports of ../shared/data/crush-tests (Van Lew's UCLA data): plausibility of the
// fit against what the data README states. Skipped when the folder is absent.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "crushtest/batch_fit.h"
#include "crushtest/batch_statistics.h"
#include "crushtest/curve_reader.h"
#include "stats/descriptive.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace crushtest_real_data_test {

using namespace pebbledem;
using namespace pebbledem::crushtest;
namespace fs = std::filesystem;

namespace {
const fs::path kData = PEBBLEDEM_CRUSH_DATA_DIR;

#define REQUIRE_DATA(folder)                                                                    \
  if (!fs::is_directory(kData / folder)) GTEST_SKIP() << "real crush data not found at " << (kData / folder).string()

// As the data README prescribes: Li2TiO3 (E_bulk 124 GPa, nu 0.24), UCLA nickel-alloy anvils.
AnalysisSettings ucla_li2tio3(FitMethod method = FitMethod::least_squares) {
  AnalysisSettings s;
  s.material = *physics::find_material("li2tio3");
  s.anvil = physics::kUclaNickelAlloyAnvil;
  s.method = method;
  return s;
}

struct Fitted {
  CurveInput input;
  BatchFit batch;
};
Fitted fit_folder(const std::string& folder, const AnalysisSettings& settings) {
  Fitted f{read_crush_input(kData / folder), {}};
  f.batch = fit_batch(f.input.pebbles, settings);
  return f;
}

double flagged_fraction(const BatchFit& b) {
  return static_cast<double>(std::count_if(b.fitted.begin(), b.fitted.end(), [](const PebbleFit& p) { return p.flagged(); })) /
         static_cast<double>(b.fitted.size());
}
}  // namespace

TEST(RealData, Nfri140902MatchesTheDataReadme) {
  REQUIRE_DATA("li2tio3-nfri-1mm/140902-v=0.1mms");
  const Fitted f = fit_folder("li2tio3-nfri-1mm/140902-v=0.1mms", ucla_li2tio3());
  EXPECT_EQ(f.batch.read, 48u);  // the 6 bad_pebbles sit in a subfolder, not read
  ASSERT_EQ(f.batch.fitted.size(), 48u);
  const BatchStatistics s = batch_statistics(f.batch.fitted, false, 10);

  // README: Weibull MLE of the maximum force, shape about 7.0 and scale about 42.8 N, mean 40.2
  // +- 6.2 N. Same data, same estimator: within 0.1 in shape and 0.2 N in scale.
  ASSERT_TRUE(s.crush_force_N.weibull);
  EXPECT_NEAR(s.crush_force_N.weibull->distribution.shape, 7.0, 0.1);
  EXPECT_NEAR(s.crush_force_N.weibull->distribution.scale, 42.8, 0.2);
  EXPECT_NEAR(s.crush_force_N.mean, 40.2, 0.1);
  EXPECT_NEAR(s.crush_force_N.sd, 6.2, 0.1);
  // README: mean strain energy to maximum force about 0.32 mJ (measured 0.317).
  EXPECT_NEAR(s.strain_energy_J.mean, 0.32e-3, 0.01e-3);
  // README: least squares of Eq. 2 with a free contact offset gives a median of about 64 GPa, a
  // mean of about 71 GPa, seven of 48 above bulk, up to about 200 GPa. Measured: median 68.9,
  // mean 73.4, seven above bulk, 200.6 GPa. Band: median 60-75, mean 65-80, 6-8 above bulk.
  EXPECT_GT(s.E_GPa.median, 60.0);
  EXPECT_LT(s.E_GPa.median, 75.0);
  EXPECT_GT(s.E_GPa.mean, 65.0);
  EXPECT_LT(s.E_GPa.mean, 80.0);
  const auto above = std::count_if(f.batch.fitted.begin(), f.batch.fitted.end(), [](const PebbleFit& p) { return p.kappa > 1.0; });
  EXPECT_GE(above, 6);
  EXPECT_LE(above, 8);
  EXPECT_NEAR(s.E_GPa.max, 200.0, 20.0);

  for (const PebbleFit& p : f.batch.fitted) {
    // The crush point is the maximum force, as the header's "Maximum force" (printed to 6 digits).
    ASSERT_TRUE(p.machine.max_force_N);
    EXPECT_NEAR(p.crush_force_N, *p.machine.max_force_N, 1e-5 * p.crush_force_N) << p.pebble;
    // Our W (from the contact, or from the first sample of a pre-loaded record) against the
    // Zwick's (from travel 0): within 1 % (a run-in of a few mN contributes to the Zwick's only).
    ASSERT_TRUE(p.machine.strain_energy_J);
    EXPECT_NEAR(p.strain_energy_J / *p.machine.strain_energy_J, 1.0, 0.01) << p.pebble;
    EXPECT_GT(p.r2, 0.85) << p.pebble;
  }
}

TEST(RealData, Nfri140902ScanReproducesTheExperimentersMethod) {
  // README: the experimenter's kappa scan gives a mean of about 57 GPa. Ours (same idea, start
  // force from the smoothed curve) gives 59 GPa; band 52-62 GPa, capped at E_bulk by construction.
  REQUIRE_DATA("li2tio3-nfri-1mm/140902-v=0.1mms");
  const Fitted f = fit_folder("li2tio3-nfri-1mm/140902-v=0.1mms", ucla_li2tio3(FitMethod::scan));
  ASSERT_EQ(f.batch.fitted.size(), 48u);
  const BatchStatistics s = batch_statistics(f.batch.fitted, false, 10);
  EXPECT_GT(s.E_GPa.mean, 52.0);
  EXPECT_LT(s.E_GPa.mean, 62.0);
  EXPECT_LE(s.E_GPa.max, 124.0 + 1e-9);
}

TEST(RealData, FlagsPickOutThePebblesTheExperimenterSetAside) {
  // The experimenter moved 6 pebbles to bad_pebbles/ (140902) and 12 to long_strain/ (140903).
  // Measured: 15 of those 18 are flagged, against 27 of the 86 accepted ones. Bands: at least 70 %
  // of the set-aside and at most 40 % of the accepted.
  REQUIRE_DATA("li2tio3-nfri-1mm/140903-v=0.05mms/long_strain");
  const auto settings = ucla_li2tio3();
  const Fitted bad = fit_folder("li2tio3-nfri-1mm/140902-v=0.1mms/bad_pebbles", settings);
  const Fitted long_strain = fit_folder("li2tio3-nfri-1mm/140903-v=0.05mms/long_strain", settings);
  const Fitted good_a = fit_folder("li2tio3-nfri-1mm/140902-v=0.1mms", settings);
  const Fitted good_b = fit_folder("li2tio3-nfri-1mm/140903-v=0.05mms", settings);
  EXPECT_EQ(good_b.batch.fitted.size(), 38u);
  const double set_aside = (flagged_fraction(bad.batch) * 6 + flagged_fraction(long_strain.batch) * 12) / 18;
  const double accepted = (flagged_fraction(good_a.batch) * 48 + flagged_fraction(good_b.batch) * 38) / 86;
  EXPECT_GE(set_aside, 0.7);
  EXPECT_LE(accepted, 0.4);
  // Every bad pebble fits poorly (R^2 below 0.98).
  for (const auto& p : bad.batch.fitted) EXPECT_LT(p.r2, 0.98) << p.pebble;
}

TEST(RealData, IprTabSeparatedWithDecimalCommas) {
  REQUIRE_DATA("ipr-85-1mm");
  const Fitted f = fit_folder("ipr-85-1mm", ucla_li2tio3());
  ASSERT_EQ(f.batch.fitted.size(), 51u);
  for (const PebbleFit& p : f.batch.fitted) {
    ASSERT_TRUE(p.machine.preload_N);
    EXPECT_DOUBLE_EQ(*p.machine.preload_N, 0.1);
    EXPECT_NEAR(p.crush_force_N, *p.machine.max_force_N, 1e-5 * p.crush_force_N) << p.pebble;
    EXPECT_GT(p.diameter_m, 0.7e-3);
    EXPECT_LT(p.diameter_m, 1.2e-3);
  }
  // Much softer than NFRI: measured median E 20.6 GPa; band 10-35 GPa.
  const BatchStatistics s = batch_statistics(f.batch.fitted, false, 10);
  EXPECT_GT(s.E_GPa.median, 10.0);
  EXPECT_LT(s.E_GPa.median, 35.0);
}

TEST(RealData, IprBatch3LoadCellLimitIsFlagged) {
  // About one file in five runs on past an abrupt drop: the crush point is still the maximum,
  // as the header says. Pebbles that reached the 100 N load cell are flagged with --force-limit-N.
  REQUIRE_DATA("ipr-batch3");
  AnalysisSettings settings = ucla_li2tio3();
  settings.force_limit_N = 100.0;
  const Fitted f = fit_folder("ipr-batch3", settings);
  ASSERT_EQ(f.batch.fitted.size(), 41u);
  int at_limit = 0, header_at_limit = 0;
  for (const PebbleFit& p : f.batch.fitted) {
    if (p.pebble == "singlePebbleIPR_batch3_16") {
      // The machine detected the break at 68.93 N and unloaded to 34.29 N (just under half), then
      // the rubble was loaded again to 82.59 N, the header's "Maximum force". The crush is the
      // peak before the drop.
      EXPECT_NEAR(p.crush_force_N, 68.9277, 1e-4);
      EXPECT_NEAR(*p.machine.max_force_N, 82.5948, 1e-4);
      EXPECT_TRUE(p.landmarks.drop_recorded);
    } else {
      EXPECT_NEAR(p.crush_force_N, *p.machine.max_force_N, 1e-5 * p.crush_force_N) << p.pebble;
    }
    at_limit += std::count(p.flags.begin(), p.flags.end(), std::string(kFlagForceLimit)) > 0;
    header_at_limit += *p.machine.max_force_N >= 100.0;  // the header, an independent reading
  }
  EXPECT_EQ(at_limit, header_at_limit);
  EXPECT_GE(at_limit, 10);
}

}  // namespace crushtest_real_data_test
}  // namespace
