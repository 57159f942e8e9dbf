#pragma once
// The scene of the MPI correctness tests: the shipped 300-pebble packing in the small oedometer of
// the reliability tests (periodic y, walls at x = +-5 R, bottom and platen), friction and gravity
// on, stirred with random velocities of a few m/s so that in 1,000 steps pebbles cross the
// sub-domain boundary (migration with contact history), cross the periodic faces (wrapping), and
// rebuild the lists every few dozen steps; the platen moves down into the bed (wall loads).
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <span>
#include <memory>
#include <string>

#include "dem/simulation.h"
#include "io/config_reader.h"
#include "io/packing_csv.h"
#include "parallel/communicator.h"
#include "parallel/halo_exchange.h"
#include "scenario/compression.h"
#include "stats/random_stream.h"

namespace pebbledem::mpitest {

// A test's body on every rank of a split run: test_mpi (mpi_main.cpp, under mpirun) runs it as it
// is on each process; test_thread_ranks (thread_ranks_main.cpp) on PEBBLEDEM_TEST_RANKS thread
// ranks (2 unless set) of one process. Each main defines this.
void on_ranks(void (*body)());

// The value summed over the ranks, on every rank.
inline std::uint64_t sum_over_ranks(std::uint64_t value) {
  auto v = static_cast<std::int64_t>(value);
  parallel::world().all_reduce(std::span<std::int64_t>(&v, 1), parallel::Communicator::Op::sum);
  return static_cast<std::uint64_t>(v);
}

inline scenario::RunConfig bed_config() {
  return io::parse_config(
      "[bed]\nn_pebbles = 300\nhalf_width_x_mm = 1.25\nhalf_width_y_mm = 1.0\n"
      "[load]\nmax_stress_MPa = 1\nplaten_velocity_m_s = 0.5\n[output]\nstress_rows = 60\nvtu_snapshots = 0\n",
      "mpi-test-bed");
}

inline std::filesystem::path packing_path() {
  return std::filesystem::path(PEBBLEDEM_SOURCE_DIR) / "tests" / "reliability" / "data" / "bed300_packing.csv";
}

// The packing with a random velocity of up to `speed` [m/s] per pebble plus `speed` along y (seeded:
// the same on every rank) and the platen driven into the bed at `platen_speed`.
inline scenario::CompressionSetup stirred_bed(double speed, double platen_speed = 0.5) {
  const auto config = bed_config();
  dem::ParticleStore store;
  io::add_to_store(io::read_packing_csv(packing_path(), io::packing_defaults(config)), store);
  stats::RandomStream random(2024);
  for (std::size_t i = 0; i < store.size(); ++i) {
    store.vx[i] = random.uniform(-speed, speed);
    store.vy[i] = random.uniform(-speed, speed) + speed;  // and a drift along y: the bed slides through the periodic faces
    store.vz[i] = random.uniform(-speed, speed);
    store.wx[i] = random.uniform(-1e3, 1e3);
  }
  auto setup = scenario::make_compression(config, std::move(store));
  if (setup.frame.platen >= 0) setup.simulation.walls()[setup.frame.platen].velocity = platen_speed;
  // A thin skin (a twentieth of a radius): rebuilds, wraps and migrations every few dozen steps.
  setup.simulation.settings().skin_m = 0.05 * 0.25e-3;
  return setup;
}

// Splits `sim` between the ranks (a halo of 2 R_max + skin), pebbles sent to their sub-domains;
// the boundaries balance pebble counts unless `by` says otherwise.
inline std::unique_ptr<parallel::HaloExchange> split(dem::Simulation& sim, double max_imbalance,
                                                     const parallel::GridRequest& request = {},
                                                     parallel::LoadBalance::By by = parallel::LoadBalance::By::count) {
  double max_radius = 0;
  for (double r : sim.particles().radius) max_radius = std::max(max_radius, r);
  auto exchange = std::make_unique<parallel::HaloExchange>(sim.particles(), sim.domain(), 2 * max_radius + sim.settings().skin_m,
                                                           parallel::LoadBalance{by, max_imbalance}, request);
  sim.redistribute(exchange.get(), true);
  return exchange;
}

}  // namespace pebbledem::mpitest

// TEST(suite, name) whose body runs on every rank (mpitest::on_ranks).
#define RANKS_TEST(suite, name)                                                  \
  static void suite##_##name##_on_a_rank();                                      \
  TEST(suite, name) { ::pebbledem::mpitest::on_ranks(&suite##_##name##_on_a_rank); } \
  static void suite##_##name##_on_a_rank()
