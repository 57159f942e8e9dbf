// The crush prediction on hand-made contacts, where the answer is known in closed form.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/crush_prediction.h"
#include "physics/hertz.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace analysis_crush_prediction_test {

using namespace pebbledem;

namespace {
analysis::ContactRecord contact(std::uint32_t i, std::int64_t j, double fn, double E_star, double R_star) {
  analysis::ContactRecord c;
  c.i = i, c.j = j, c.normal_force_N = fn, c.E_star_Pa = E_star, c.R_star_m = R_star;
  return c;
}
}  // namespace

TEST(CrushPrediction, ThresholdIsEq7AndConventionHalvesEnergy) {
  const double E_star = physics::effective_modulus(90e9, 0.24, 90e9, 0.24), R_star = 0.125e-3;
  // W = 20.9 uJ: F_c = 9.37 N (total) or 6.18 N (half), physics-notes 8.2.
  const std::vector<double> W = {20.9e-6, 20.9e-6};
  const std::vector<analysis::ContactRecord> at_8N = {contact(0, 1, 8.0, E_star, R_star)};
  auto total = analysis::crushed_pebbles(at_8N, W, physics::LabEnergyPerContact::total);
  auto half = analysis::crushed_pebbles(at_8N, W, physics::LabEnergyPerContact::half);
  EXPECT_FALSE(total[0]);
  EXPECT_FALSE(total[1]);
  EXPECT_TRUE(half[0]);
  EXPECT_TRUE(half[1]);
  const std::vector<analysis::ContactRecord> at_9_5N = {contact(0, -1, 9.5, E_star, R_star)};  // a wall contact
  total = analysis::crushed_pebbles(at_9_5N, W, physics::LabEnergyPerContact::total);
  EXPECT_TRUE(total[0]);
  EXPECT_FALSE(total[1]);
}

TEST(CrushPrediction, RepeatedDrawsMatchWeibullProbability) {
  // One contact per pebble at force F: P(crush) = P(F_c(W) < F) = F_W(W*) with W* the energy whose
  // critical force is F: W* = (F / (C E*^0.4 R*^0.2))^(5/3). 2000 pebbles x 200 draws: the mean
  // crushed fraction within 4 standard errors of the exact probability.
  const double E_star = 47.76e9, R_star = 0.125e-3, F = 6.0;
  const stats::Weibull strength{2.81, 23.5e-6};
  const std::size_t n = 2000;
  std::vector<analysis::ContactRecord> contacts;
  for (std::uint32_t i = 0; i < n; ++i) contacts.push_back(contact(i, -1, F, E_star, R_star));
  const auto p = analysis::predict_crushing(contacts, n, strength, physics::LabEnergyPerContact::total, 200, 11);
  const double W_star = std::pow(F / (physics::crush_constant() * std::pow(E_star, 0.4) * std::pow(R_star, 0.2)), 5.0 / 3.0);
  const double expected = 100.0 * strength.cdf(W_star);
  const double se = 100.0 * std::sqrt(strength.cdf(W_star) * (1 - strength.cdf(W_star)) / (n * 200.0));
  EXPECT_NEAR(p.mean_crushed_percent, expected, 4 * se);
  // The spread between draws is binomial: sd = sqrt(p(1-p)/n), within 15 %.
  EXPECT_NEAR(p.sd_crushed_percent / (se * std::sqrt(200.0)), 1.0, 0.15);
}

}  // namespace analysis_crush_prediction_test
}  // namespace
