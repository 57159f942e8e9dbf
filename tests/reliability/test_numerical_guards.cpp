// Numerical guards (scenario/numerical_guards.h): each failure is provoked and must stop the run
// with a message naming the step, the pebbles by id and the likely cause; through the CLI, the
// last good state is left as a checkpoint for inspection. A normal run never trips them (the
// kill/resume and determinism tests run the same bed to 1 MPa with the guards on).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>

#include "common/error.h"
#include "io/checkpoint.h"
#include "io/config_reader.h"
#include "io/packing_csv.h"
#include "process_runner.h"
#include "scenario/compression.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace reliability_numerical_guards_test {

using namespace pebbledem;
using namespace pebbledem::reliability;

namespace {

scenario::RunConfig bed_config(const std::string& extra = "") {
  return io::parse_config(small_bed_config() + extra, "guard-test");
}

dem::ParticleStore bed_packing(const scenario::RunConfig& config) {
  dem::ParticleStore store;
  io::add_to_store(io::read_packing_csv(small_bed_packing(), io::packing_defaults(config)), store);
  return store;
}

// Runs the programme and returns the SimulationError's message ("" if none).
std::string failure_of(const scenario::RunConfig& config, dem::ParticleStore particles) {
  auto setup = scenario::make_compression(config, std::move(particles));
  scenario::CompressionObserver ignore;
  scenario::ProgressReporter quiet("test", true);
  try {
    scenario::run_compression(setup, config, ignore, quiet);
  } catch (const SimulationError& e) {
    return e.what();
  }
  return {};
}

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace

TEST(NumericalGuards, TimeStepTwentyTimesTooLarge) {
  auto config = bed_config();
  auto particles = bed_packing(config);
  const double chosen = scenario::make_compression(config, particles).simulation.settings().timestep_s;
  config.time.timestep_s = 20 * chosen;
  const std::string message = failure_of(config, std::move(particles));
  std::printf("[ measured ] %s\n", message.c_str());
  EXPECT_TRUE(has(message, "step ")) << message;
  EXPECT_TRUE(has(message, "pebble")) << message;
  EXPECT_TRUE(has(message, "time step")) << message;
  EXPECT_TRUE(has(message, "too large")) << message;
}

TEST(NumericalGuards, PlatenTooFast) {
  auto config = bed_config("");
  config.load.platen_velocity_m_s = 1000.0;
  const std::string message = failure_of(config, bed_packing(config));
  std::printf("[ measured ] %s\n", message.c_str());
  EXPECT_TRUE(has(message, "overlap")) << message;
  EXPECT_TRUE(has(message, "platen is too fast")) << message;
}

TEST(NumericalGuards, PebblePlacedOverlappingAWallIsRefusedAtTheStart) {
  auto config = bed_config();
  auto particles = bed_packing(config);
  // The lowest pebble sunk to 70 % of its radius above the bottom wall (clear of its neighbours).
  std::size_t low = 0;
  for (std::size_t i = 0; i < particles.size(); ++i)
    if (particles.z[i] < particles.z[low]) low = i;
  const auto id = std::to_string(particles.id[low]);
  particles.z[low] = 0.7 * particles.radius[low];
  const std::string message = failure_of(config, std::move(particles));
  std::printf("[ measured ] %s\n", message.c_str());
  EXPECT_TRUE(has(message, "step 0:")) << message;
  EXPECT_TRUE(has(message, "pebble " + id + " overlaps the bottom wall by 30")) << message;
  EXPECT_TRUE(has(message, "before the first step")) << message;
}

TEST(NumericalGuards, NonFiniteThroughWallOutOfBoxAndEnergy) {
  auto config = bed_config();
  auto setup = scenario::make_compression(config, bed_packing(config));
  auto& sim = setup.simulation;
  scenario::GuardLimits limits;
  const double energy = scenario::available_energy(sim);
  ASSERT_EQ(scenario::check_numerics(sim, limits, energy), "");
  auto& p = sim.particles();
  const std::size_t i = 11;
  const auto id = std::to_string(p.id[i]);

  const double saved_vx = p.vx[i];
  p.vx[i] = std::nan("");
  EXPECT_TRUE(has(scenario::check_numerics(sim, limits, energy), "non-finite position, velocity or force of pebble " + id));
  p.vx[i] = 1e3;  // 0.08 J against ~1e-9 J put in
  const std::string fast = scenario::check_numerics(sim, limits, energy);
  EXPECT_TRUE(has(fast, "kinetic energy")) << fast;
  EXPECT_TRUE(has(fast, "pebble " + id)) << fast;
  p.vx[i] = saved_vx;

  const double saved_z = p.z[i];
  p.z[i] = -0.5 * p.radius[i];
  EXPECT_TRUE(has(scenario::check_numerics(sim, limits, energy), "pebble " + id + " passed through the bottom wall"));
  p.z[i] = 10.0;
  EXPECT_TRUE(has(scenario::check_numerics(sim, limits, energy), "pebble " + id + " left the box"));
  p.z[i] = saved_z;
  EXPECT_EQ(scenario::check_numerics(sim, limits, energy), "");
}

TEST(NumericalGuards, CliLeavesTheLastGoodStateAsCheckpoint) {
  const fs::path scratch = scratch_dir("guard");
  // 9 x the step this bed's estimate gives (4.41e-8 s), 1.8 x the critical one: the network
  // check warns of it at step 1,000, and the bed blows up some 500 steps later, after its last
  // passed guard check, so the CLI replays to that from the run's start.
  std::ofstream(scratch / "bed.toml") << small_bed_config() << "[time]\ntimestep_s = 4e-7\n";
  const fs::path out = scratch / "out";
  const int status = run({"run", (scratch / "bed.toml").string(), "--packing", small_bed_packing().string(), "--out",
                          out.string(), "--quiet"},
                         scratch / "log");
  const std::string log = slurp(scratch / "log");
  EXPECT_EQ(status, 3) << log;
  EXPECT_TRUE(has(log, "error: simulation stopped: step ")) << log;
  // The step above the critical one is warned of once: the replay to the last good state takes
  // the same steps again, and says nothing of them.
  EXPECT_TRUE(has(log, "replaying iterations 0 to ")) << log;
  const auto first_warning = log.find("above the critical step");
  ASSERT_NE(first_warning, std::string::npos) << log;
  EXPECT_EQ(log.find("above the critical step", first_warning + 1), std::string::npos) << log;
  ASSERT_TRUE(fs::exists(out / "checkpoint.bin")) << log;
  EXPECT_TRUE(fs::exists(out / "state_before_failure.csv"));
  const auto checkpoint = io::read_checkpoint(out / "checkpoint.bin");
  const auto failed_at = log.substr(log.find("stopped: step ") + 14);
  EXPECT_LT(checkpoint.simulation.steps, std::stoull(failed_at)) << log;
  fs::remove_all(scratch);
}

// A serial run keeps no copy of its last good state while it steps: after a guard's failure it
// replays from its last checkpoint (a fresh run's start, or a periodic one) to the last check that
// passed, and writes that. The state must be the run's own at that check, to the bit, whichever
// checkpoint the replay starts from. The overlap guard at 0.4 % of the radius trips this bed's
// loading after some 23,000 steps.
TEST(NumericalGuards, TheLastGoodStateIsReplayedToTheLastPassedCheckBitForBit) {
  const fs::path scratch = scratch_dir("guard_replay");
  const std::string extra = "[time]\nmax_overlap_fraction = 0.004\n";
  std::ofstream(scratch / "bed.toml") << small_bed_config() << extra;
  struct Failed {
    io::Checkpoint checkpoint;
    std::uint64_t failed_at = 0, replayed_from = 0;
  };
  const auto fail = [&](const std::string& name, std::vector<std::string> more) {
    std::vector<std::string> args{"run", (scratch / "bed.toml").string(), "--packing", small_bed_packing().string(), "--out",
                                  (scratch / name).string(), "--quiet"};
    args.insert(args.end(), more.begin(), more.end());
    const int status = run(args, scratch / (name + ".log"));
    const std::string log = slurp(scratch / (name + ".log"));
    EXPECT_EQ(status, 3) << log;
    EXPECT_TRUE(has(log, "overlap")) << log;
    Failed f;
    f.checkpoint = io::read_checkpoint(scratch / name / "checkpoint.bin");
    f.failed_at = std::stoull(log.substr(log.find("stopped: step ") + 14));
    EXPECT_TRUE(has(log, "replaying iterations ")) << log;
    if (has(log, "replaying iterations ")) f.replayed_from = std::stoull(log.substr(log.find("replaying iterations ") + 21));
    return f;
  };
  const Failed from_start = fail("start", {});
  const Failed from_periodic = fail("periodic", {"--checkpoint-every-steps", "1000"});
  const std::uint64_t good = from_start.checkpoint.compression.iteration;
  std::printf("[ measured ] failed at step %llu, last good state at %llu, replayed from %llu and %llu\n",
              static_cast<unsigned long long>(from_start.failed_at), static_cast<unsigned long long>(good),
              static_cast<unsigned long long>(from_start.replayed_from), static_cast<unsigned long long>(from_periodic.replayed_from));
  EXPECT_EQ(from_start.replayed_from, 0u);
  EXPECT_GT(from_periodic.replayed_from, 0u) << "the second run did not replay from a periodic checkpoint";
  EXPECT_GT(good, 1000u) << "the guard tripped too early to test a replay";
  EXPECT_EQ(good % scenario::CompressionRun::guard_every, 0u);
  EXPECT_LT(good, from_start.failed_at);
  EXPECT_LE(from_start.failed_at - good, scenario::CompressionRun::guard_every) << "not the last check that passed";
  EXPECT_EQ(from_periodic.checkpoint.compression.iteration, good);

  // The run's own state at that check, stepped here without a failure to come.
  auto config = bed_config(extra);
  auto setup = scenario::make_compression(config, bed_packing(config));
  scenario::CompressionObserver ignore;
  scenario::ProgressReporter quiet("test", true);
  scenario::CompressionRun reference(setup, config, ignore, quiet);
  while (reference.state().iteration < good)
    reference.advance(good - reference.state().iteration, dem::Simulation::StepEnd::settled);
  const auto by_id = [](const dem::ParticleStore& s) {
    std::map<std::uint32_t, std::array<double, 9>> m;
    for (std::size_t i = 0; i < s.size(); ++i)
      if (s.is_local(i)) m[s.id[i]] = {s.x[i], s.y[i], s.z[i], s.vx[i], s.vy[i], s.vz[i], s.wx[i], s.wy[i], s.wz[i]};
    return m;
  };
  const auto expected = by_id(setup.simulation.particles());
  ASSERT_EQ(expected.size(), 300u);
  for (const Failed* f : {&from_start, &from_periodic}) {
    const auto got = by_id(f->checkpoint.simulation.particles);
    ASSERT_EQ(got.size(), expected.size());
    std::size_t differ = 0;
    for (const auto& [id, values] : expected) differ += std::memcmp(got.at(id).data(), values.data(), sizeof values) != 0;
    EXPECT_EQ(differ, 0u) << "pebbles whose position, velocity or spin differ from the run's own at iteration " << good;
    EXPECT_EQ(f->checkpoint.simulation.steps, setup.simulation.step_count());
  }
  fs::remove_all(scratch);
}

// The same on 2 thread ranks: the state is gathered on rank 0 and written whole, every pebble of the
// bed (the gathered state was once moved into the checkpoint first, leaving a header-only file).
TEST(NumericalGuards, SplitRunLeavesTheWholeLastGoodState) {
  const fs::path scratch = scratch_dir("guard_ranks");
  std::ofstream(scratch / "bed.toml") << small_bed_config() << "[time]\ntimestep_s = 8.8e-7\n";
  const fs::path out = scratch / "out";
  const int status = run({"run", (scratch / "bed.toml").string(), "--packing", small_bed_packing().string(), "--out",
                          out.string(), "--quiet", "--ranks", "2"},
                         scratch / "log");
  const std::string log = slurp(scratch / "log");
  EXPECT_EQ(status, 3) << log;
  ASSERT_TRUE(fs::exists(out / "checkpoint.bin")) << log;
  const std::string state = slurp(out / "state_before_failure.csv");
  EXPECT_EQ(std::count(state.begin(), state.end(), '\n'), 301) << "header and 300 pebbles";
  EXPECT_EQ(io::read_checkpoint(out / "checkpoint.bin").simulation.particles.size(), 300u);
  fs::remove_all(scratch);
}

TEST(NumericalGuards, NeighbourSearchRefusesNonFinitePositionsInsteadOfHanging) {
  // Before this check, an infinite coordinate made the grid sizing loop run forever and a NaN one
  // indexed outside the grid.
  auto config = bed_config();
  auto setup = scenario::make_compression(config, bed_packing(config));
  auto& sim = setup.simulation;
  for (double bad : {std::nan(""), std::numeric_limits<double>::infinity()}) {
    sim.particles().x[3] = bad;
    sim.invalidate_neighbors();
    try {
      sim.step();
      ADD_FAILURE() << "no error for a coordinate of " << bad;
    } catch (const SimulationError& e) {
      EXPECT_TRUE(has(e.what(), "non-finite position")) << e.what();
    }
  }
}

}  // namespace reliability_numerical_guards_test
}  // namespace
