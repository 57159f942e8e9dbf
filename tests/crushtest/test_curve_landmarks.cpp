// Contact, crush and noise detection on curves with known landmarks.
#include <gtest/gtest.h>

#include "common/error.h"
#include "crushtest/curve_landmarks.h"
#include "curve_builders.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace crushtest_curve_landmarks_test {

using namespace pebbledem;
using namespace pebbledem::crushtest;
using namespace pebbledem::crushtest::testing;

TEST(Landmarks, CrushIsThePeakBeforeTheFirstDropEvenIfRubbleRisesHigher) {
  HertzCurveSpec spec;
  CrushCurve c = hertz_curve(spec);
  const std::size_t peak = c.size() - 1;
  append_rubble(c, 0.1, 1.4, 80);  // rubble recompacts to 1.4 times the crush force
  const CurveLandmarks m = find_landmarks(c);
  EXPECT_EQ(m.crush, peak);
  EXPECT_TRUE(m.drop_recorded);
  EXPECT_FALSE(m.loaded_from_start);
  // Noiseless: the load starts where the force first exceeds 0.5 % of the crush force,
  // i.e. at u = 0.005^(2/3) of the crush travel (one sample of slack for the grid).
  const double u_start = c.travel_m[m.load_start] - spec.contact_m;
  EXPECT_NEAR(u_start, std::pow(0.005, 2.0 / 3.0) * spec.crush_travel_m, spec.crush_travel_m / spec.points_to_crush);
}

TEST(Landmarks, RecordEndingAtTheMaximumAndNoisyRunIn) {
  HertzCurveSpec spec;
  spec.noise_N = 0.01 * prefactor(spec) * std::pow(spec.crush_travel_m, 1.5);  // 1 % of the crush force
  const CrushCurve c = hertz_curve(spec);
  const CurveLandmarks m = find_landmarks(c);
  EXPECT_FALSE(m.drop_recorded);
  // With noise the recorded maximum is one of the last samples (within 3 % of the crush travel).
  EXPECT_GE(m.crush, c.size() - 1 - static_cast<std::size_t>(0.03 * spec.points_to_crush));
  // The noise estimate from the run-in is within 25 % of the true sd (60 differences).
  EXPECT_NEAR(m.noise_N, spec.noise_N, 0.25 * spec.noise_N);
  EXPECT_GT(c.travel_m[m.load_start], spec.contact_m);  // the threshold crossing is after the contact
}

TEST(Landmarks, PreloadedRecordIsLoadedFromItsFirstSample) {
  HertzCurveSpec spec;
  spec.contact_m = -1e-6;  // 1 um of overlap before the first sample
  const CurveLandmarks m = find_landmarks(hertz_curve(spec));
  EXPECT_TRUE(m.loaded_from_start);
  EXPECT_EQ(m.load_start, 0u);
}

TEST(Landmarks, AWobbleAtFirstTouchIsNotACrush) {
  // A few mN that rise and fall back during the run-in must not end the curve.
  HertzCurveSpec spec;
  CrushCurve c = hertz_curve(spec);
  c.force_N[20] = 0.004;
  c.force_N[21] = 0.001;
  EXPECT_EQ(find_landmarks(c).crush, c.size() - 1);
}

TEST(Landmarks, UnusableCurvesAreRefusedWithALineNumber) {
  HertzCurveSpec spec;
  spec.noise_N = 0.05;
  CrushCurve flat = hertz_curve(spec, [](double) { return 0.0; });
  try {
    find_landmarks(flat);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("test.csv: pebble 'test': the force never rises clear of the noise"), std::string::npos) << e.what();
  }
  spec = HertzCurveSpec{};
  spec.points_to_crush = 5;
  spec.run_in_points = 20;
  try {
    find_landmarks(hertz_curve(spec));
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    // Five steps past the contact, the first above the threshold: 5 samples to the crush.
    EXPECT_NE(std::string(e.what()).find("test.csv: pebble 'test': only 5 samples from the start of the load (line 23) to the crush (line 27)"),
              std::string::npos)
        << e.what();
  }
  CrushCurve tiny;
  tiny.pebble = "t";
  tiny.source = "t.csv";
  tiny.travel_m = {0, 1e-6};
  tiny.force_N = {0, 1};
  EXPECT_THROW(find_landmarks(tiny), InputError);
}

}  // namespace crushtest_curve_landmarks_test
}  // namespace
