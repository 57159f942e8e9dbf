#include "parallel/halo_exchange.h"

#include <time.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>

#include "common/error.h"
#include "dem/neighbor_search.h"
#include "parallel/communicator.h"
#include "parallel/mpi_session.h"
#include "parallel/pebble_records.h"

namespace pebbledem::parallel {

double thread_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double halo_width(const dem::Simulation& sim, bool over_all_ranks) {
  double max_radius = 0;
  for (double radius : sim.particles().radius) max_radius = std::max(max_radius, radius);
  if (over_all_ranks) max_radius = all_max(max_radius);
  return 2.0 * max_radius + sim.settings().skin_m;
}

namespace {

double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

constexpr std::size_t kHaloRecord = 14;     // id, x y z, v, w, radius, two compliances, mass
constexpr std::size_t kRefreshRecord = 9;   // x y z, v, w
constexpr std::size_t kHistogramBins = 4096;
constexpr const char* kRefreshSizeMismatch =
    "halo refresh: a neighbour sent a different number of pebbles than at the last rebuild";

// CPU time of the calling thread spent in a scope (the time a collective call burns while it waits for
// another rank: on a shared machine, what the split costs besides the wall time).
// Only when `on` (HaloExchange::account_cpu): each read of the clock is a system call.
struct CpuSpent {
  double* into;
  double start;
  CpuSpent(double& total, bool on) : into(on ? &total : nullptr), start(on ? thread_cpu_s() : 0.0) {}
  ~CpuSpent() {
    if (into) *into += thread_cpu_s() - start;
  }
  CpuSpent(const CpuSpent&) = delete;
  CpuSpent& operator=(const CpuSpent&) = delete;
};

const std::vector<double>& coordinate(const dem::ParticleStore& s, int axis) { return axis == 0 ? s.x : axis == 1 ? s.y : s.z; }

// The bed's extent per axis as {-min, max} pairs (-inf for a rank without pebbles), over all ranks
// unless every rank holds the whole bed (`replicated`): the box of a compression reaches far
// above the bed along z, so the grid and the cuts go by the pebbles.
std::array<double, 6> bed_extent(const dem::ParticleStore& s, bool replicated, Communicator& comm) {
  std::array<double, 6> extent;
  extent.fill(-std::numeric_limits<double>::infinity());
  for (int a = 0; a < 3; ++a) {
    const auto& c = coordinate(s, a);
    for (std::size_t i = 0; i < s.size(); ++i)
      extent[2 * a] = std::max(extent[2 * a], -c[i]), extent[2 * a + 1] = std::max(extent[2 * a + 1], c[i]);
  }
  if (!replicated) comm.all_reduce(std::span<double>(extent), Communicator::Op::max);
  return extent;
}

}  // namespace

struct HaloExchange::Impl {
  std::unique_ptr<Communicator> comm;  // a duplicate of the calling thread's world()
  int rank = 0, size = 1;
  Decomposition d;
  double halo_width = 0;
  LoadBalance balance;
  double work_at_last_check = 0;  // the rank's cumulative work seconds (migrate's argument) at the last look
  bool account_cpu = false;       // CpuSpent in every call (account_cpu())
  std::size_t id_bound = 0;
  // One link per split axis, in axis order: what was sent to each face neighbour at the last halo
  // build (store entries, re-sent at every refresh) and where the copies received from it sit.
  struct Link {
    int axis = 0;
    int neighbour[2] = {-1, -1};
    std::vector<std::uint32_t> send[2];
    std::size_t recv_begin[2] = {0, 0}, recv_count[2] = {0, 0};
  };
  std::vector<Link> links;
  std::vector<double> out[2], in[2];   // message buffers, reused
  std::vector<int> destination_of_id;  // migration scratch, by id
  bool cuts_just_placed = false;        // by the constructor: the first migrate does not rebalance
  ExchangeStatistics stats;

  // The refresh of links[from] onwards, in order (copies received along one axis go on along
  // the next); pack_refresh and unpack_refresh are its halves for one link.
  void refresh_links(dem::ParticleStore& s, std::size_t from);
  void pack_refresh(const Link& link, const dem::ParticleStore& s);
  // The sizes the link's neighbours send at a refresh (fixed at the last build).
  static std::array<std::size_t, 2> refresh_sizes(const Link& link) {
    return {link.recv_count[0] * kRefreshRecord, link.recv_count[1] * kRefreshRecord};
  }
  // Whether `values` had the size that the last build implies.
  static bool unpack_refresh(const Link& link, int side, std::span<const double> values, dem::ParticleStore& s);

  // weight: what each of this rank's pebbles adds to the histograms (1 for counts).
  void place_cuts(const dem::ParticleStore& s, bool replicated, double weight = 1.0);
  void maybe_rebalance(const dem::ParticleStore& s, double work_seconds);
};

HaloExchange::HaloExchange(const dem::ParticleStore& particles, const dem::Domain& box, double halo_width, const LoadBalance& balance,
                           const GridRequest& request, bool replicated)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.comm = world().duplicate();
  m.rank = m.comm->rank(), m.size = m.comm->size();
  m.halo_width = halo_width;
  m.balance = balance;
  const auto extent = bed_extent(particles, replicated, *m.comm);
  double ids = 0;
  for (auto id : particles.id) ids = std::max(ids, static_cast<double>(id) + 1.0);
  if (!replicated) m.comm->all_reduce(std::span<double>(&ids, 1), Communicator::Op::max);
  m.id_bound = static_cast<std::size_t>(ids);
  std::array<double, 3> lo{}, hi{};
  for (int a = 0; a < 3; ++a) {
    const auto ua = static_cast<std::size_t>(a);
    lo[ua] = box.lo[ua], hi[ua] = box.hi[ua];
    m.d.periodic[ua] = box.periodic[ua], m.d.box_lo[ua] = box.lo[ua], m.d.box_hi[ua] = box.hi[ua];
    if (!box.periodic[ua] && std::isfinite(extent[ua * 2])) lo[ua] = -extent[ua * 2], hi[ua] = extent[ua * 2 + 1];
  }
  m.d.grid = choose_grid(m.size, box, lo, hi, halo_width, request);
  m.place_cuts(particles, replicated);
  m.cuts_just_placed = true;
}

HaloExchange::~HaloExchange() = default;

int HaloExchange::rank() const { return impl_->rank; }
int HaloExchange::ranks() const { return impl_->size; }
bool HaloExchange::splits_axis(int axis) const { return impl_->d.grid[static_cast<std::size_t>(axis)] > 1; }
const Decomposition& HaloExchange::decomposition() const { return impl_->d; }
const ExchangeStatistics& HaloExchange::statistics() const { return impl_->stats; }
void HaloExchange::account_cpu(bool on) { impl_->account_cpu = on; }

// Boundaries at pebble-count quantiles of each split axis: from this rank's pebbles when every rank
// holds the whole bed, else from the histograms summed over ranks.
void HaloExchange::Impl::place_cuts(const dem::ParticleStore& s, bool replicated, double weight) {
  const auto extent = bed_extent(s, replicated, *comm);
  for (int a = 0; a < 3; ++a) {
    const auto ua = static_cast<std::size_t>(a);
    if (d.grid[ua] < 2) continue;
    const auto& c = coordinate(s, a);
    AxisHistogram h;
    if (d.periodic[ua]) {  // the period, whose faces bound the end sub-domains
      h.lo = d.box_lo[ua], h.hi = d.box_hi[ua];
    } else {
      h.lo = -extent[ua * 2];
      h.hi = std::max(extent[ua * 2 + 1], h.lo) + 1e-12;
    }
    h.counts.assign(kHistogramBins, 0.0);
    for (std::size_t i = 0; i < s.size(); ++i) h.add(c[i], weight);
    if (!replicated) comm->all_reduce(std::span<double>(h.counts), Communicator::Op::sum);
    d.cuts[ua] = quantile_cuts(h, d.grid[ua], halo_width, d.periodic[ua]);
  }
}

void HaloExchange::Impl::maybe_rebalance(const dem::ParticleStore& s, double work_seconds) {
  // The measure of each rank's load: its pebbles, or the seconds it worked since the last look
  // (one rebuild interval: what the cores give changes over a run).
  const double work = work_seconds - work_at_last_check;
  const bool by_time = balance.by == LoadBalance::By::time;
  double load[2] = {by_time ? work : static_cast<double>(s.size()), 0.0};
  load[1] = load[0];
  comm->all_reduce(std::span<double>(load, 1), Communicator::Op::sum);
  comm->all_reduce(std::span<double>(load + 1, 1), Communicator::Op::max);
  // Below a millisecond of work in all (a rebuild right after a split or a restart) the clock says
  // more about the timer than about the cores.
  if (load[0] <= (by_time ? 1e-3 : 0.0)) return;
  work_at_last_check = work_seconds;
  if (load[1] * size <= balance.max_imbalance * load[0]) return;
  // A pebble of this rank weighs what one cost it; a rank without pebbles adds nothing.
  const double weight = by_time ? (s.size() > 0 ? work / static_cast<double>(s.size()) : 0.0) : 1.0;
  place_cuts(s, false, weight);
  ++stats.rebalances;
}

void HaloExchange::migrate(dem::ParticleStore& s, dem::HistorySnapshot& history, const dem::RebuildReference* reference,
                           bool replicated, double work_seconds) {
  const CpuSpent cpu(impl_->stats.mpi_cpu_seconds, impl_->account_cpu);
  Impl& m = *impl_;
  const double start = now_s();
  std::vector<double>* x0 = reference ? reference->x0 : nullptr;
  std::vector<double>* y0 = reference ? reference->y0 : nullptr;
  std::vector<double>* z0 = reference ? reference->z0 : nullptr;
  if (!replicated && !m.cuts_just_placed) m.maybe_rebalance(s, work_seconds);
  if (m.cuts_just_placed) m.work_at_last_check = work_seconds;
  m.cuts_just_placed = false;
  const std::size_t n = s.size();
  std::vector<int> destination(n);
  for (std::size_t i = 0; i < n; ++i) destination[i] = m.d.owner_of(s.x[i], s.y[i], s.z[i]);
  std::vector<std::uint32_t> keep;
  for (std::size_t i = 0; i < n; ++i)
    if (destination[i] == m.rank) keep.push_back(static_cast<std::uint32_t>(i));
  const auto apply = [&](std::vector<double>* v) {
    if (!v) return;
    std::vector<double> kept(keep.size());
    for (std::size_t k = 0; k < keep.size(); ++k) kept[k] = (*v)[keep[k]];
    v->swap(kept);
  };

  if (replicated) {  // every rank holds the whole bed: keep this rank's part, send nothing
    s.permute(keep);
    apply(x0), apply(y0), apply(z0);
    m.stats.halo_seconds += now_s() - start;
    return;
  }

  // Per destination: [pebbles, pair entries, wall entries, records...]. A pebble takes every
  // history entry that names it, so that its new rank finds the springs of all its contacts.
  std::vector<std::vector<double>> outgoing(static_cast<std::size_t>(m.size));
  std::vector<std::vector<double>> peb(static_cast<std::size_t>(m.size)), pairs(static_cast<std::size_t>(m.size)),
      walls(static_cast<std::size_t>(m.size));
  m.destination_of_id.assign(m.id_bound, -1);
  std::size_t leaving = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (destination[i] == m.rank) continue;
    pack_pebble(s, i, x0, y0, z0, peb[static_cast<std::size_t>(destination[i])]);
    if (s.id[i] < m.id_bound) m.destination_of_id[s.id[i]] = destination[i];
    ++leaving;
  }
  if (leaving) {
    HistoryEntries entries;
    append_entries(history, entries);
    const auto to = [&](double id) { const auto k = static_cast<std::size_t>(id); return k < m.id_bound ? m.destination_of_id[k] : -1; };
    for (std::size_t e = 0; e < entries.pairs.size(); e += kHistoryRecord) {
      const int a = to(entries.pairs[e]), b = to(entries.pairs[e + 1]);
      const double* r = &entries.pairs[e];
      if (a >= 0) pairs[static_cast<std::size_t>(a)].insert(pairs[static_cast<std::size_t>(a)].end(), r, r + kHistoryRecord);
      if (b >= 0 && b != a) pairs[static_cast<std::size_t>(b)].insert(pairs[static_cast<std::size_t>(b)].end(), r, r + kHistoryRecord);
    }
    for (std::size_t e = 0; e < entries.walls.size(); e += kHistoryRecord) {
      const int a = to(entries.walls[e]);
      const double* r = &entries.walls[e];
      if (a >= 0) walls[static_cast<std::size_t>(a)].insert(walls[static_cast<std::size_t>(a)].end(), r, r + kHistoryRecord);
    }
  }
  std::vector<std::vector<double>> send(static_cast<std::size_t>(m.size)), recv;
  for (std::size_t r = 0; r < send.size(); ++r) {
    if (peb[r].empty() && pairs[r].empty() && walls[r].empty()) continue;
    send[r] = {static_cast<double>(peb[r].size() / kPebbleRecord), static_cast<double>(pairs[r].size() / kHistoryRecord),
               static_cast<double>(walls[r].size() / kHistoryRecord)};
    send[r].insert(send[r].end(), peb[r].begin(), peb[r].end());
    send[r].insert(send[r].end(), pairs[r].begin(), pairs[r].end());
    send[r].insert(send[r].end(), walls[r].begin(), walls[r].end());
  }
  m.comm->all_to_all(send, recv);

  s.permute(keep);
  apply(x0), apply(y0), apply(z0);
  m.stats.migrated_pebbles += leaving;
  HistoryEntries merged;
  bool any_history = false;
  for (const auto& from : recv) {
    if (from.empty()) continue;
    std::size_t at = 0;
    const auto n_peb = static_cast<std::size_t>(from[at]), n_pair = static_cast<std::size_t>(from[at + 1]),
               n_wall = static_cast<std::size_t>(from[at + 2]);
    at += 3;
    for (std::size_t k = 0; k < n_peb; ++k, at += kPebbleRecord) unpack_pebble(&from[at], s, x0, y0, z0);
    if (n_pair + n_wall && !any_history) append_entries(history, merged), any_history = true;
    merged.pairs.insert(merged.pairs.end(), from.begin() + static_cast<std::ptrdiff_t>(at),
                        from.begin() + static_cast<std::ptrdiff_t>(at + n_pair * kHistoryRecord));
    at += n_pair * kHistoryRecord;
    merged.walls.insert(merged.walls.end(), from.begin() + static_cast<std::ptrdiff_t>(at),
                        from.begin() + static_cast<std::ptrdiff_t>(at + n_wall * kHistoryRecord));
  }
  if (any_history) history = snapshot_from_entries(merged, m.id_bound);
  m.stats.halo_seconds += now_s() - start;
}

void HaloExchange::build_halo(dem::ParticleStore& s, double cutoff, std::vector<dem::ImageOffset>& offsets) {
  const CpuSpent cpu(impl_->stats.mpi_cpu_seconds, impl_->account_cpu);
  Impl& m = *impl_;
  const double start = now_s();
  m.links.clear();
  m.stats.halo_copies = 0;
  m.stats.refresh_bytes = 0;
  for (int a = 0; a < 3; ++a) {
    if (m.d.grid[static_cast<std::size_t>(a)] < 2) continue;
    Impl::Link link;
    link.axis = a;
    link.neighbour[0] = m.d.neighbour(m.rank, a, -1);
    link.neighbour[1] = m.d.neighbour(m.rank, a, +1);
    const double lo = m.d.lower(m.rank, a), hi = m.d.upper(m.rank, a);
    const auto& c = coordinate(s, a);
    // Owned pebbles and the copies received along earlier axes (edges and corners), raw also
    // across the wrap of a periodic axis. A periodic axis split in two has the same neighbour on
    // both sides: an entry near both faces goes once (its one raw copy there serves both faces,
    // the copy near the far face and its periodic image near the other), not twice.
    const bool same_rank_both_sides = link.neighbour[0] >= 0 && link.neighbour[0] == link.neighbour[1];
    for (std::size_t e = 0; e < s.extended_size(); ++e) {
      const bool low = link.neighbour[0] >= 0 && c[e] < lo + cutoff;
      if (low) link.send[0].push_back(static_cast<std::uint32_t>(e));
      if (link.neighbour[1] >= 0 && c[e] >= hi - cutoff && !(low && same_rank_both_sides)) link.send[1].push_back(static_cast<std::uint32_t>(e));
    }
    for (int d = 0; d < 2; ++d) {
      auto& out = m.out[d];
      out.clear();
      for (std::uint32_t e : link.send[d])
        out.insert(out.end(), {static_cast<double>(s.pebble_id(e)), s.x[e], s.y[e], s.z[e], s.vx[e], s.vy[e], s.vz[e], s.wx[e],
                               s.wy[e], s.wz[e], s.radius[e], s.elastic_compliance[e], s.shear_compliance[e], s.mass[e]});
      m.stats.refresh_bytes += static_cast<double>(link.send[d].size() * kRefreshRecord * sizeof(double));
    }
    m.comm->swap_with_neighbours(link.neighbour, m.out, m.in);
    for (int d = 0; d < 2; ++d) {
      link.recv_begin[d] = s.extended_size();
      link.recv_count[d] = m.in[d].size() / kHaloRecord;
      for (std::size_t k = 0; k < link.recv_count[d]; ++k) {
        const double* r = &m.in[d][k * kHaloRecord];
        s.add_halo(static_cast<std::uint32_t>(r[0]), {r[1], r[2], r[3]}, {r[4], r[5], r[6]}, {r[7], r[8], r[9]}, r[10], r[11], r[12], r[13]);
        offsets.push_back({0, 0, 0});
      }
      m.stats.halo_copies += link.recv_count[d];
    }
    m.links.push_back(std::move(link));
  }
  m.stats.halo_seconds += now_s() - start;
}

void HaloExchange::Impl::pack_refresh(const Link& link, const dem::ParticleStore& s) {
  for (int side = 0; side < 2; ++side) {
    out[side].resize(link.send[side].size() * kRefreshRecord);
    double* o = out[side].data();
    for (std::uint32_t e : link.send[side]) {
      o[0] = s.x[e], o[1] = s.y[e], o[2] = s.z[e], o[3] = s.vx[e], o[4] = s.vy[e], o[5] = s.vz[e];
      o[6] = s.wx[e], o[7] = s.wy[e], o[8] = s.wz[e];
      o += kRefreshRecord;
    }
  }
}

bool HaloExchange::Impl::unpack_refresh(const Link& link, int side, std::span<const double> values, dem::ParticleStore& s) {
  const auto from = static_cast<std::size_t>(side);
  if (values.size() != link.recv_count[from] * kRefreshRecord) return false;
  const double* r = values.data();
  for (std::size_t k = 0, e = link.recv_begin[from]; k < link.recv_count[from]; ++k, ++e, r += kRefreshRecord) {
    s.x[e] = r[0], s.y[e] = r[1], s.z[e] = r[2], s.vx[e] = r[3], s.vy[e] = r[4], s.vz[e] = r[5];
    s.wx[e] = r[6], s.wy[e] = r[7], s.wz[e] = r[8];
  }
  return true;
}

void HaloExchange::Impl::refresh_links(dem::ParticleStore& s, std::size_t from) {
  for (std::size_t l = from; l < links.size(); ++l) {
    const Link& link = links[l];
    pack_refresh(link, s);
    comm->swap_with_neighbours(link.neighbour, out, in, refresh_sizes(link).data());
    for (int side = 0; side < 2; ++side)
      if (!unpack_refresh(link, side, in[side], s)) throw SimulationError(kRefreshSizeMismatch);
  }
}

void HaloExchange::refresh_halo(dem::ParticleStore& s) {
  const CpuSpent cpu(impl_->stats.mpi_cpu_seconds, impl_->account_cpu);
  Impl& m = *impl_;
  const double start = now_s();
  m.refresh_links(s, 0);
  ++m.stats.refreshes;
  const double took = now_s() - start;
  m.stats.halo_seconds += took;
  m.stats.fastest_refresh_seconds = std::min(m.stats.fastest_refresh_seconds, took);
}

double HaloExchange::sum_max_and_refresh(std::span<ExactSum> sums, std::span<std::uint64_t> counts, double value,
                                         dem::ParticleStore& s) {
  const CpuSpent cpu(impl_->stats.mpi_cpu_seconds, impl_->account_cpu);
  Impl& m = *impl_;
  const double start = now_s();
  // The first link's refresh goes with the reductions; the links after it need what arrives
  // along it (edges and corners), so they follow. Without a link (nothing split), a link with no
  // neighbours: nothing sent or received.
  static const Impl::Link kNoLink;
  const Impl::Link& first = m.links.empty() ? kNoLink : m.links.front();
  m.pack_refresh(first, s);
  struct Unpack final : Communicator::Receiver {
    const Impl::Link& link;
    dem::ParticleStore& store;
    bool sizes_agree = true;
    Unpack(const Impl::Link& l, dem::ParticleStore& st) : link(l), store(st) {}
    void receive(int side, std::span<const double> values) noexcept override {
      sizes_agree = Impl::unpack_refresh(link, side, values, store) && sizes_agree;
    }
  } unpack(first, s);
  const double largest = all_sum_max_and_swap(*m.comm, sums, counts, value, first.neighbour, m.out, Impl::refresh_sizes(first).data(), unpack);
  if (!unpack.sizes_agree) throw SimulationError(kRefreshSizeMismatch);
  m.refresh_links(s, 1);
  ++m.stats.refreshes;
  const double took = now_s() - start;
  m.stats.reduction_seconds += took;
  ++m.stats.step_ends;
  m.stats.step_end_seconds += took;
  m.stats.fastest_step_end_seconds = std::min(m.stats.fastest_step_end_seconds, took);
  return largest;
}

void HaloExchange::exchange_field(std::vector<double>& values, int components) {
  const CpuSpent cpu(impl_->stats.mpi_cpu_seconds, impl_->account_cpu);
  Impl& m = *impl_;
  const auto c = static_cast<std::size_t>(components);
  for (const auto& link : m.links) {
    for (int d = 0; d < 2; ++d) {
      auto& out = m.out[d];
      out.clear();
      for (std::uint32_t e : link.send[d]) out.insert(out.end(), values.begin() + static_cast<std::ptrdiff_t>(e * c),
                                                      values.begin() + static_cast<std::ptrdiff_t>((e + 1) * c));
    }
    const std::size_t expected[2] = {link.recv_count[0] * c, link.recv_count[1] * c};
    m.comm->swap_with_neighbours(link.neighbour, m.out, m.in, expected);
    for (int d = 0; d < 2; ++d) {
      if (m.in[d].size() != link.recv_count[d] * c) throw SimulationError("halo field exchange: unexpected size from a neighbour");
      std::copy(m.in[d].begin(), m.in[d].end(), values.begin() + static_cast<std::ptrdiff_t>(link.recv_begin[d] * c));
    }
  }
}

double HaloExchange::max(double value) {
  const CpuSpent cpu(impl_->stats.mpi_cpu_seconds, impl_->account_cpu);
  const double start = now_s();
  impl_->comm->all_reduce(std::span<double>(&value, 1), Communicator::Op::max);
  impl_->stats.reduction_seconds += now_s() - start;
  return value;
}

void HaloExchange::begin_max(double value) {
  const CpuSpent cpu(impl_->stats.mpi_cpu_seconds, impl_->account_cpu);
  impl_->comm->begin_max(value);
}

double HaloExchange::end_max() {
  const CpuSpent cpu(impl_->stats.mpi_cpu_seconds, impl_->account_cpu);
  const double start = now_s();
  const double value = impl_->comm->end_max();
  impl_->stats.reduction_seconds += now_s() - start;
  return value;
}

bool HaloExchange::any(bool value) {
  const CpuSpent cpu(impl_->stats.mpi_cpu_seconds, impl_->account_cpu);
  std::int64_t v = value ? 1 : 0;
  impl_->comm->all_reduce(std::span<std::int64_t>(&v, 1), Communicator::Op::max);
  return v != 0;
}

std::uint64_t HaloExchange::sum(std::uint64_t value) {
  const CpuSpent cpu(impl_->stats.mpi_cpu_seconds, impl_->account_cpu);
  auto v = static_cast<std::int64_t>(value);
  impl_->comm->all_reduce(std::span<std::int64_t>(&v, 1), Communicator::Op::sum);
  return static_cast<std::uint64_t>(v);
}

void HaloExchange::sum(std::span<ExactSum> sums, std::span<std::uint64_t> counts) {
  const CpuSpent cpu(impl_->stats.mpi_cpu_seconds, impl_->account_cpu);
  const double start = now_s();
  all_sum(sums, counts);  // parallel/mpi_session: the words of each accumulator added as integers
  const double took = now_s() - start;
  impl_->stats.reduction_seconds += took;
  impl_->stats.fastest_sum_seconds = std::min(impl_->stats.fastest_sum_seconds, took);
}

std::string HaloExchange::first_message(const std::string& local) {
  const CpuSpent cpu(impl_->stats.mpi_cpu_seconds, impl_->account_cpu);
  Impl& m = *impl_;
  std::int64_t winner = local.empty() ? m.size : m.rank;
  m.comm->all_reduce(std::span<std::int64_t>(&winner, 1), Communicator::Op::min);
  if (winner == m.size) return {};
  std::vector<char> message;
  if (m.rank == winner) message.assign(local.begin(), local.end());
  m.comm->broadcast(message, static_cast<int>(winner));
  return {message.begin(), message.end()};
}

}  // namespace pebbledem::parallel
