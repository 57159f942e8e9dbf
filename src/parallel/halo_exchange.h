#pragma once
// The exchange of a decomposed run (dem/subdomain_exchange.h): one sub-domain per rank of the
// calling thread's world() (parallel/communicator.h: MPI ranks or thread ranks) on the grid of
// parallel/decomposition.h; halo copies of pebbles within the halo
// width of a sub-domain's faces, gathered axis by axis from the face neighbours (copies received
// along one axis are passed on along the next, which covers edges and corners); migration of
// pebbles that left their sub-domain, with their contact history; load balance by moving the
// boundaries to quantiles of the ranks' measured time per pebble (or of the pebble count) when the
// largest rank passes max_imbalance x the mean (decomposition.h: LoadBalance); exact reductions. Along a split periodic axis the end sub-domains are neighbours across the wrap, and
// the copies cross it raw (unshifted): the receiving rank's periodic images (dem/periodic_images)
// then put every pair across the face in the frame the serial run uses (dem/pair_orientation.h).
// A serial run never makes one; thread ranks need no MPI build.
#include <cstdint>
#include <memory>
#include <string>

#include "dem/simulation.h"
#include "dem/subdomain_exchange.h"
#include "parallel/decomposition.h"

namespace pebbledem::parallel {

// What the exchange did, for summary.json and docs/scaling.md.
struct ExchangeStatistics {
  std::uint64_t rebalances = 0;          // times the boundaries moved
  std::uint64_t migrated_pebbles = 0;    // pebbles sent to another rank (this rank)
  std::uint64_t halo_copies = 0;         // halo copies received at the last build (this rank)
  std::uint64_t refreshes = 0;           // halo refreshes (one per step between rebuilds)
  double refresh_bytes = 0;              // bytes sent per refresh at the last build (this rank)
  double halo_seconds = 0;               // wall time in builds and refreshes of the halo
  double reduction_seconds = 0;          // wall time in reductions
  // CPU time of the calling thread in all of the above, with HaloExchange::account_cpu(true)
  // only: two reads of the thread's CPU clock a call, each a system call (5 % of a step of bed A.1
  // on 2 thread ranks on our VM, where system calls are dear), so off unless a benchmark asks.
  double mpi_cpu_seconds = 0;
  // The quickest halo refresh and exact-sum reduction seen: their cost when no rank waits for
  // another (on a loaded machine the means above are mostly waiting).
  double fastest_refresh_seconds = 1e300;
  double fastest_sum_seconds = 1e300;
  // The steps that drifted ahead end in one meeting (sum_max_and_refresh): its wall time, in
  // reduction_seconds too (it is mostly the wait for the slower rank), and its quickest.
  std::uint64_t step_ends = 0;
  double step_end_seconds = 0;
  double fastest_step_end_seconds = 1e300;
};

// The halo width of a split of `sim`'s bed: the neighbour cutoff plus the skin, 2 max radius +
// skin [m]; over all ranks (collective) when `over_all_ranks` (each rank holds part of the bed).
double halo_width(const dem::Simulation& sim, bool over_all_ranks);

// CPU time of the calling thread [s] (a thread rank's own, where the process's counts every rank).
double thread_cpu_s();

class HaloExchange final : public dem::SubdomainExchange {
 public:
  // Collective over world(). With `replicated`, every rank holds the whole bed in
  // `particles` (a gathered checkpoint); without, each holds some part of it (a distributed start:
  // a block of the packing's rows, or all of it on rank 0 and none elsewhere), and the first
  // migrate() sends every pebble to its rank. The grid (decomposition.h: choose_grid, within
  // `request`) and the first boundaries (pebble-count quantiles) come from the whole bed either
  // way, identically on every rank. halo_width: the neighbour cutoff plus the skin,
  // 2 max radius + skin [m], the same on every rank. A split periodic axis keeps the box's length:
  // the run must not rescale it (Simulation::rescale_periodic_axis refuses).
  HaloExchange(const dem::ParticleStore& particles, const dem::Domain& box, double halo_width, const LoadBalance& balance,
               const GridRequest& request = {}, bool replicated = true);
  ~HaloExchange() override;

  int rank() const override;
  int ranks() const override;
  bool splits_axis(int axis) const override;
  void migrate(dem::ParticleStore& store, dem::HistorySnapshot& history, const dem::RebuildReference* reference,
               bool replicated, double work_seconds) override;
  void build_halo(dem::ParticleStore& store, double cutoff, std::vector<dem::ImageOffset>& offsets) override;
  void refresh_halo(dem::ParticleStore& store) override;
  void exchange_field(std::vector<double>& values, int components) override;
  double max(double value) override;
  void begin_max(double value) override;
  double end_max() override;
  bool any(bool value) override;
  std::uint64_t sum(std::uint64_t value) override;
  void sum(std::span<ExactSum> sums, std::span<std::uint64_t> counts) override;
  double sum_max_and_refresh(std::span<ExactSum> sums, std::span<std::uint64_t> counts, double value,
                             dem::ParticleStore& store) override;
  std::string first_message(const std::string& local) override;

  const Decomposition& decomposition() const;
  const ExchangeStatistics& statistics() const;
  // Whether the messages and reductions count their CPU time (ExchangeStatistics::mpi_cpu_seconds).
  void account_cpu(bool on);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pebbledem::parallel
