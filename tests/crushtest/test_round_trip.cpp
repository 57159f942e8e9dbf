// Synthetic round trip: synth-crush's curves, through the CSV text, back through the fit.
#include <gtest/gtest.h>

#include <algorithm>

#include "crushtest/batch_fit.h"
#include "crushtest/batch_statistics.h"
#include "crushtest/curve_reader.h"
#include "crushtest/synthetic_curves.h"
#include "stats/weibull.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace crushtest_round_trip_test {

using namespace pebbledem;
using namespace pebbledem::crushtest;

namespace {
struct RoundTrip {
  std::vector<SyntheticPebble> truth;
  BatchFit batch;
};

RoundTrip round_trip(const SyntheticSettings& synth, FitMethod method = FitMethod::least_squares) {
  RoundTrip r;
  r.truth = make_synthetic_batch(synth);
  AnalysisSettings settings;
  settings.material = synth.material;
  settings.anvil = synth.anvil;
  settings.method = method;
  const auto loaded = parse_long_format(synthetic_long_csv(r.truth), "synthetic.csv", "synthetic");
  r.batch = fit_batch(loaded, settings);
  return r;
}

SyntheticSettings li4sio4(std::uint64_t seed) {
  SyntheticSettings s;
  s.material = *physics::find_material("li4sio4");
  s.seed = seed;
  return s;
}
}  // namespace

TEST(RoundTrip, EveryKappaWithinThreePercentAtOnePercentNoise) {
  const RoundTrip r = round_trip(li4sio4(1));
  ASSERT_EQ(r.batch.fitted.size(), r.truth.size());
  ASSERT_TRUE(r.batch.skipped.empty());
  double worst_kappa = 0.0, worst_energy = 0.0;
  for (std::size_t i = 0; i < r.truth.size(); ++i) {
    const PebbleFit& f = r.batch.fitted[i];
    const SyntheticPebble& t = r.truth[i];
    ASSERT_EQ(f.pebble, t.id);
    // The requirement: every kappa within 3 % at 1 % force noise.
    EXPECT_NEAR(f.kappa / t.kappa, 1.0, 0.03) << t.id;
    // W: the noisy maximum may sit a few samples before the true crush (each is 0.5 % of W at
    // 500 samples), so 5 %.
    EXPECT_NEAR(f.strain_energy_J / t.strain_energy_J, 1.0, 0.05) << t.id;
    EXPECT_NEAR(f.crush_force_N / t.crush_force_N, 1.0, 0.04) << t.id;  // peak of noisy samples: a few sd of 1 %
    EXPECT_NEAR(f.contact_offset_m, t.contact_offset_m, 0.02 * t.crush_travel_m) << t.id;
    worst_kappa = std::max(worst_kappa, std::fabs(f.kappa / t.kappa - 1.0));
    worst_energy = std::max(worst_energy, std::fabs(f.strain_energy_J / t.strain_energy_J - 1.0));
    // Hertzian curves raise no shape flags; only a true kappa above 1 is flagged.
    for (const auto& flag : f.flags) EXPECT_EQ(flag, kFlagKappaAbove1) << t.id;
    EXPECT_EQ(f.kappa > 1.0, !f.flags.empty()) << t.id;
  }
  RecordProperty("worst_kappa_error", std::to_string(worst_kappa));
  RecordProperty("worst_energy_error", std::to_string(worst_energy));
}

TEST(RoundTrip, WeibullParametersWithinSamplingError) {
  // Three seeds of 40 pebbles. The fitted Weibull of the fitted kappas lies within 3 standard
  // errors of the generating law, and within 3 % (shape) and 1 % (scale) of the Weibull fitted to
  // the true kappas, i.e. the fit itself adds almost nothing to the sampling error. Same for W
  // with 6 % and 2 % (W carries the crush-point scatter).
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const SyntheticSettings synth = li4sio4(seed);
    const RoundTrip r = round_trip(synth);
    const BatchStatistics s = batch_statistics(r.batch.fitted, false, 10);
    ASSERT_TRUE(s.kappa.weibull && s.strain_energy_J.weibull);
    std::vector<double> true_kappa, true_energy;
    for (const auto& t : r.truth) {
      true_kappa.push_back(t.kappa);
      true_energy.push_back(t.strain_energy_J);
    }
    const auto tk = stats::fit_weibull_mle(true_kappa), tw = stats::fit_weibull_mle(true_energy);
    const auto& k = *s.kappa.weibull;
    const auto& w = *s.strain_energy_J.weibull;
    EXPECT_NEAR(k.distribution.shape, synth.kappa.shape, 3 * k.shape_se) << seed;
    EXPECT_NEAR(k.distribution.scale, synth.kappa.scale, 3 * k.scale_se) << seed;
    EXPECT_NEAR(w.distribution.shape, synth.strain_energy_J.shape, 3 * w.shape_se) << seed;
    EXPECT_NEAR(w.distribution.scale, synth.strain_energy_J.scale, 3 * w.scale_se) << seed;
    EXPECT_NEAR(k.distribution.shape / tk.distribution.shape, 1.0, 0.03) << seed;
    EXPECT_NEAR(k.distribution.scale / tk.distribution.scale, 1.0, 0.01) << seed;
    EXPECT_NEAR(w.distribution.shape / tw.distribution.shape, 1.0, 0.06) << seed;
    EXPECT_NEAR(w.distribution.scale / tw.distribution.scale, 1.0, 0.02) << seed;
    EXPECT_GT(s.kappa.ks->p_value, 0.05) << seed;  // a Weibull sample passes its own KS test
  }
}

TEST(RoundTrip, PreloadedRecordsWithoutRunIn) {
  // Records that start in contact under a 0.3 N pre-load: the contact lies before the first
  // sample and is still found; kappa within 3 %; W within 5 % with the Hertz energy below the
  // pre-load (without it, weak pebbles would lose up to 5 %).
  SyntheticSettings synth = li4sio4(4);
  synth.preload_N = 0.3;
  const RoundTrip r = round_trip(synth);
  ASSERT_EQ(r.batch.fitted.size(), r.truth.size());
  for (std::size_t i = 0; i < r.truth.size(); ++i) {
    EXPECT_LT(r.truth[i].contact_offset_m, 0.0);
    EXPECT_NEAR(r.batch.fitted[i].kappa / r.truth[i].kappa, 1.0, 0.03) << r.truth[i].id;
    EXPECT_NEAR(r.batch.fitted[i].contact_offset_m, r.truth[i].contact_offset_m, 0.02 * r.truth[i].crush_travel_m) << r.truth[i].id;
    EXPECT_NEAR(r.batch.fitted[i].strain_energy_J / r.truth[i].strain_energy_J, 1.0, 0.05) << r.truth[i].id;
  }
}

TEST(RoundTrip, ScanAndLeastSquaresAgree) {
  // The paper's scan and the least-squares fit on the same 40 noisy curves: within 3 % for every
  // pebble whose kappa the scan can reach (true kappa below 0.98), and the batch means within 1 %.
  const SyntheticSettings synth = li4sio4(5);
  const RoundTrip lsq = round_trip(synth, FitMethod::least_squares);
  const RoundTrip scan = round_trip(synth, FitMethod::scan);
  ASSERT_EQ(lsq.batch.fitted.size(), scan.batch.fitted.size());
  double sum_lsq = 0.0, sum_scan = 0.0;
  int compared = 0;
  for (std::size_t i = 0; i < lsq.truth.size(); ++i) {
    if (lsq.truth[i].kappa >= 0.98) {
      EXPECT_DOUBLE_EQ(scan.batch.fitted[i].kappa, 1.0);
      continue;
    }
    EXPECT_NEAR(scan.batch.fitted[i].kappa / lsq.batch.fitted[i].kappa, 1.0, 0.03) << lsq.truth[i].id;
    sum_lsq += lsq.batch.fitted[i].kappa;
    sum_scan += scan.batch.fitted[i].kappa;
    ++compared;
  }
  EXPECT_GT(compared, 35);
  EXPECT_NEAR(sum_scan / sum_lsq, 1.0, 0.01);
}

}  // namespace crushtest_round_trip_test
}  // namespace
