// The strain origin (scenario/seating.h): the last upward crossing of the seating stress before the
// stress reaches confirm_factor times it. The sequences below are platen stresses step by step, as
// bed A.1 gives them at 40 mm/s: an inertial transient over the seating stress, a fall back below
// it, then the rise that carries the load.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "io/checkpoint.h"
#include "scenario/compression.h"
#include "scenario/packing.h"
#include "scenario/seating.h"
#include "small_bed.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace scenario_seating_test {

using namespace pebbledem;
using scenario::seating_step;

struct Origin {
  double height_m = 0;         // 0: not fixed
  int changes = 0;             // steps at which something changed (a call for a settled step)
  std::vector<double> candidates;
};

// Runs the rule over (stress, height) steps as CompressionRun::step does, until the origin is fixed.
Origin follow(const std::vector<std::pair<double, double>>& steps, double seating_Pa, double factor) {
  Origin o;
  double candidate = 0;
  for (const auto& [stress, height] : steps) {
    const auto s = seating_step(stress, height, candidate, seating_Pa, factor);
    // A step that changes nothing must leave the candidate alone (the time blocks rely on it).
    if (!s.changes) {
      EXPECT_EQ(s.candidate_m, candidate) << "at " << stress << " Pa";
    }
    o.changes += s.changes;
    candidate = s.candidate_m;
    o.candidates.push_back(candidate);
    if (s.fixed) {
      o.height_m = candidate;
      break;
    }
  }
  return o;
}

// Stresses of bed A.1's first contacts at 40 mm/s (Pa), heights falling 0.56 um a step.
const std::vector<std::pair<double, double>> kTransient = {
    {1326, 11.1965e-3}, {2283, 11.1959e-3}, {4013, 11.1948e-3}, {5077, 11.1942e-3}, {5227, 11.1937e-3},
    {4572, 11.1926e-3}, {3570, 11.1914e-3}, {3858, 11.1909e-3}, {5157, 11.1903e-3}, {7600, 11.1897e-3},
    {9400, 11.1892e-3}, {12000, 11.1886e-3}, {30000, 11.1870e-3}};

TEST(Seating, ATransientOverTheSeatingStressIsNotSeating) {
  const Origin o = follow(kTransient, 5e3, 2.0);
  // The crossing at 5,157 Pa (11.1903 mm), not the transient's at 5,077 Pa (11.1942 mm).
  EXPECT_DOUBLE_EQ(o.height_m, 11.1903e-3);
  // Calls: the transient's crossing, its fall back below, the real crossing, the origin fixed at 12 kPa.
  EXPECT_EQ(o.changes, 4);
  EXPECT_DOUBLE_EQ(o.candidates[3], 11.1942e-3);  // the transient was a candidate while it lasted
  EXPECT_EQ(o.candidates[5], 0.0);
}

TEST(Seating, AConfirmFactorOfOneIsTheFirstCrossing) {
  const Origin o = follow(kTransient, 5e3, 1.0);
  EXPECT_DOUBLE_EQ(o.height_m, 11.1942e-3);
  EXPECT_EQ(o.changes, 1);
}

TEST(Seating, ASmoothRiseIsSeatedAtItsCrossing) {
  // At 20 mm/s the same bed rises without a transient: seating where it crosses 5 kPa.
  const std::vector<std::pair<double, double>> rise = {
      {1011, 11.1920e-3}, {1900, 11.1914e-3}, {4111, 11.1909e-3}, {8237, 11.1903e-3}, {14035, 11.1898e-3}};
  EXPECT_DOUBLE_EQ(follow(rise, 5e3, 2.0).height_m, 11.1903e-3);
  EXPECT_DOUBLE_EQ(follow(rise, 5e3, 1.0).height_m, 11.1903e-3);
  // Confirmed at 14,035 Pa with a factor of 2.5: the same origin, one call later.
  const Origin later = follow(rise, 5e3, 2.5);
  EXPECT_DOUBLE_EQ(later.height_m, 11.1903e-3);
  EXPECT_EQ(later.changes, 2);
}

TEST(Seating, NoSeatingStressSeatsAtTheFirstStep) {
  const Origin o = follow({{0.0, 11.2e-3}, {10.0, 11.19e-3}}, 0.0, 2.0);
  EXPECT_DOUBLE_EQ(o.height_m, 11.2e-3);
}

TEST(Seating, AStressThatNeverStaysUpNeverSeats) {
  const Origin o = follow({{6e3, 1.0e-2}, {4e3, 0.99e-2}, {6e3, 0.98e-2}, {4e3, 0.97e-2}}, 5e3, 2.0);
  EXPECT_EQ(o.height_m, 0.0);
  EXPECT_EQ(o.changes, 4);
  EXPECT_EQ(o.candidates.back(), 0.0);
}

// Every row of a run that takes one a step: the platen stress and the bed height.
struct Rows : scenario::CompressionObserver {
  std::vector<double> stress_Pa, platen_z_m, time_s, inertial_number;
  void on_sample(const scenario::CompressionSample& s) override {
    if (s.phase != "loading") return;
    stress_Pa.push_back(s.bed.platen_stress_Pa), platen_z_m.push_back(s.bed.platen_position_m), time_s.push_back(s.bed.time_s);
    inertial_number.push_back(s.inertial_number);
  }
};

struct Seated {
  Rows rows;
  double height_m = 0, bottom_m = 0, max_inertial_number = 0;
  std::uint64_t steps = 0, block_steps = 0;
};

Seated compress(scenario::RunConfig config, const dem::ParticleStore& packing, double factor, std::size_t time_blocks) {
  config.load.seating_confirm_factor = factor;
  config.parallel.time_blocks = time_blocks;
  scenario::ProgressReporter quiet("test", true);
  auto setup = scenario::make_compression(config, packing);
  Seated out;
  scenario::CompressionRun run(setup, config, out.rows, quiet);
  out.bottom_m = run.state().bottom_m;
  while (!run.finished()) run.advance(UINT64_MAX, dem::Simulation::StepEnd::next_drifted);
  const auto result = run.finish();
  out.height_m = result.bed_height_at_seating_m, out.steps = result.steps, out.max_inertial_number = result.max_inertial_number;
  out.block_steps = setup.simulation.block_step_count();
  return out;
}

// The rule through CompressionRun, at every step, and in time blocks: the small bed's first
// contacts at 50 mm/s cross 5 kPa, fall back below it, and cross it again 1.3 um lower before
// the stress reaches 10 kPa. A run that does not pass each step's stress through the rule (a fall
// back below not called for, a block not taken back at a crossing) seats at the first crossing
// or a step off.
TEST(Seating, ACompressionSeatsAtTheLastCrossingBeforeTheStressIsConfirmed) {
  auto config = scenes::small_bed_config(300);
  config.load.max_stress_Pa = 0.05e6;
  config.output.stress_rows = 1'000'000;  // a row every step
  scenario::ProgressReporter quiet("test", true);
  const auto packed = scenario::pack_bed(config, quiet);
  const double seating = config.load.seating_stress_Pa;

  const Seated first = compress(config, packed.particles, 1.0, 1);
  double gap_min = 1e300, gap_max = 0;
  for (std::size_t k = 1; k < first.rows.time_s.size(); ++k) {
    gap_min = std::min(gap_min, first.rows.time_s[k] - first.rows.time_s[k - 1]);
    gap_max = std::max(gap_max, first.rows.time_s[k] - first.rows.time_s[k - 1]);
  }
  ASSERT_LT(gap_max, 1.5 * gap_min) << "not a row every step of the loading";
  // The crossings in the rows, up to twice the seating stress.
  std::vector<std::size_t> crossings;
  const auto& s = first.rows.stress_Pa;
  for (std::size_t k = 1; k < s.size() && s[k] < 2 * seating; ++k)
    if (s[k] >= seating && s[k - 1] < seating) crossings.push_back(k);
  ASSERT_GE(crossings.size(), 2u) << "this bed's first contacts no longer make a transient over the seating stress";
  std::printf("[ measured ] %zu upward crossings of %.0f Pa before %.0f Pa, the first at %.6f mm, the last at %.6f mm\n",
              crossings.size(), seating, 2 * seating, 1e3 * (first.rows.platen_z_m[crossings.front()] - first.bottom_m),
              1e3 * (first.rows.platen_z_m[crossings.back()] - first.bottom_m));
  EXPECT_DOUBLE_EQ(first.height_m, first.rows.platen_z_m[crossings.front()] - first.bottom_m);

  const double last = first.rows.platen_z_m[crossings.back()] - first.bottom_m;
  const Seated confirmed = compress(config, packed.particles, 2.0, 1);
  EXPECT_DOUBLE_EQ(confirmed.height_m, last);
  // The largest inertial number on loading above the seating stress counts the rows from the
  // seating crossing on, which the run held back until the origin was fixed (not the transient's).
  double largest = 0;
  for (std::size_t k = crossings.back(); k < s.size(); ++k)
    if (s[k] >= seating) largest = std::max(largest, confirmed.rows.inertial_number[k]);
  EXPECT_DOUBLE_EQ(confirmed.max_inertial_number, largest);
  // In time blocks, with rows far apart (a row every step ends every block).
  config.output.stress_rows = 100;
  const Seated blocked = compress(config, packed.particles, 2.0, 8);
  EXPECT_DOUBLE_EQ(blocked.height_m, last) << "in time blocks of 8";
  EXPECT_GT(blocked.block_steps, blocked.steps / 2);
}

// A checkpoint taken while a crossing waits for its confirmation keeps it: the run stopped at the
// small bed's second (last) crossing and resumed from the checkpoint's bytes seats where the whole
// run does. Left out of the checkpoint, the resumed run would take the next step's height.
TEST(Seating, ARunResumedWithACrossingPendingSeatsWhereTheWholeRunDoes) {
  auto config = scenes::small_bed_config(300);
  config.load.max_stress_Pa = 0.05e6;
  scenario::ProgressReporter quiet("test", true);
  const auto packed = scenario::pack_bed(config, quiet);
  const Seated whole = compress(config, packed.particles, 2.0, 1);

  auto setup = scenario::make_compression(config, packed.particles);
  Rows rows;
  scenario::CompressionRun run(setup, config, rows, quiet);
  int crossings = 0;
  double candidate = 0;
  while (!run.finished() && crossings < 2) {
    run.step();
    if (candidate <= 0 && run.state().seating_candidate_m > 0) ++crossings;
    candidate = run.state().seating_candidate_m;
  }
  ASSERT_EQ(crossings, 2);
  ASSERT_EQ(run.state().height_at_seating_m, 0.0) << "seated at the crossing itself";
  io::Checkpoint c;
  c.config_text = "[bed]\n", c.summary_json = "{}";
  setup.simulation.save_state(c.simulation);
  c.frame = setup.frame, c.timestep_description = setup.timestep_description, c.compression = run.state();
  io::Checkpoint back = io::decode_checkpoint(io::encode_checkpoint(c), "seating-test");
  EXPECT_EQ(back.compression.seating_candidate_m, candidate);

  scenario::CompressionSetup resumed{dem::Simulation(std::move(back.simulation)), back.frame, back.timestep_description};
  Rows later;
  scenario::CompressionRun again(resumed, config, later, quiet, back.compression);
  while (!again.finished()) again.step();
  EXPECT_EQ(again.finish().bed_height_at_seating_m, whole.height_m);
}

}  // namespace scenario_seating_test
}  // namespace
