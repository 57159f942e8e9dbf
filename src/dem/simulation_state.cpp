#include "dem/simulation_state.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <type_traits>

#include <fmt/format.h>

namespace pebbledem::dem {

Simulation::Simulation(SimulationState s)
    : particles_(std::move(s.particles)),
      domain_(s.domain),
      walls_(std::move(s.walls)),
      settings_(s.settings),
      pairs_(std::move(s.pairs)),
      wall_contacts_(std::move(s.wall_contacts)),
      ghost_offsets_(std::move(s.ghost_offsets)),
      wall_loads_(std::move(s.wall_loads)),
      pending_history_(std::move(s.pending_history)),
      x0_(std::move(s.x0)),
      y0_(std::move(s.y0)),
      z0_(std::move(s.z0)),
      wall_offset0_(std::move(s.wall_offset0)),
      length0_(s.length0),
      max_displacement2_(s.max_displacement2),
      affine_closing_m_(s.affine_closing_m),
      list_reach_m_(s.list_reach_m),
      force_rebuild_(s.force_rebuild),
      time_(s.time),
      steps_(s.steps),
      rebuilds_(s.rebuilds),
      times_(s.times) {
  if (!particles_.has_constants())
    throw std::logic_error("Simulation: a state saved without the pebbles' constants (ParticleStore::complete_constants first)");
  // Checkpoints do not store ghost ids: every ghost of a saved serial state images an owned pebble.
  if (particles_.ghost_id.size() != particles_.extended_size() - particles_.size()) particles_.derive_ghost_ids();
  // A list-free state (is_list_free, tested on the members: s has been moved from).
  const std::size_t n = particles_.size();
  if (force_rebuild_ && pending_history_ && pairs_.size() == 0 && wall_contacts_.size() == 0 &&
      particles_.extended_size() == n && x0_.size() == n && y0_.size() == n && z0_.size() == n)
    rebuild_neighbors(true, false);
}

bool is_list_free(const SimulationState& s) {
  const std::size_t n = s.particles.size();
  return s.force_rebuild && s.pending_history.has_value() && s.pairs.size() == 0 && s.wall_contacts.size() == 0 &&
         s.particles.extended_size() == n && s.x0.size() == n && s.y0.size() == n && s.z0.size() == n;
}

bool make_list_free(SimulationState& s) {
  if (is_list_free(s)) return true;
  const std::size_t n = s.particles.size();
  if (s.x0.size() != n || s.y0.size() != n || s.z0.size() != n) return false;
  // Checkpoints do not store ghost ids (the restoring constructor derives them): the snapshot
  // names a pair's ghost partner by its owner's id.
  if (s.particles.ghost_id.size() != s.particles.extended_size() - n) s.particles.derive_ghost_ids();
  if (!s.pending_history) s.pending_history = take_history_snapshot(s.particles, s.pairs, s.wall_contacts);
  s.particles.clear_ghosts();
  s.pairs = PairContacts{};
  s.wall_contacts = WallContacts{};
  s.ghost_offsets.clear();
  s.force_rebuild = true;
  return true;
}

// Copy-assignment member by member, so that a state kept in memory (the numerical guards' last
// good state) reuses its vectors' capacity instead of allocating at every save.
void Simulation::save_state(SimulationState& s) const {
  require_settled("Simulation::save_state");
  s.particles = particles_;
  s.pairs = pairs_;
  s.wall_contacts = wall_contacts_;
  s.ghost_offsets = ghost_offsets_;
  s.pending_history = pending_history_;
  s.force_rebuild = force_rebuild_;
  s.x0 = x0_, s.y0 = y0_, s.z0 = z0_;
  save_state_besides_lists(s);
}

void Simulation::lend_state(const std::function<void(SimulationState&)>& use) {
  require_settled("Simulation::lend_state");
  SimulationState s;
  s.force_rebuild = force_rebuild_;
  save_state_besides_lists(s);
  const auto swap_arrays = [&] {  // the same swaps lend and give back
    std::swap(s.particles, particles_), std::swap(s.pairs, pairs_), std::swap(s.wall_contacts, wall_contacts_);
    std::swap(s.ghost_offsets, ghost_offsets_), std::swap(s.pending_history, pending_history_);
    std::swap(s.x0, x0_), std::swap(s.y0, y0_), std::swap(s.z0, z0_);
  };
  swap_arrays();
  try {
    use(s);
  } catch (...) {
    swap_arrays();
    throw;
  }
  swap_arrays();
}

void Simulation::save_list_free_state(SimulationState& s, ParticleStore::OwnedArrays arrays) const {
  require_settled("Simulation::save_list_free_state");
  const ParticleStore& p = particles_;
  const std::size_t n = p.size();
  const bool reference = x0_.size() == n && y0_.size() == n && z0_.size() == n;
  if (!reference || p.ghost_id.size() != p.extended_size() - n) {
    save_state(s);
    make_list_free(s);  // the whole state where it cannot (the reference after a removal)
    return;
  }
  s.particles.assign_owned(p, arrays);
  s.pairs = PairContacts{};
  s.wall_contacts = WallContacts{};
  s.ghost_offsets.clear();
  if (pending_history_) {
    s.pending_history = *pending_history_;
  } else {
    if (!s.pending_history) s.pending_history.emplace();
    take_history_snapshot(p, pairs_, wall_contacts_, *s.pending_history);
  }
  s.force_rebuild = true;
  s.x0 = x0_, s.y0 = y0_, s.z0 = z0_;
  save_state_besides_lists(s);
}

void Simulation::save_state_besides_lists(SimulationState& s) const {
  s.domain = domain_;
  s.walls = walls_;
  s.settings = settings_;
  s.wall_loads = wall_loads_;
  s.wall_offset0 = wall_offset0_;
  s.length0 = length0_;
  s.max_displacement2 = max_displacement2_;
  s.affine_closing_m = affine_closing_m_, s.list_reach_m = list_reach_m_;
  s.time = time_;
  s.steps = steps_;
  s.rebuilds = rebuilds_;
  s.times = times_;
}

namespace {

// Coordinates beyond this are no pebble bed: the cell grid's sizing would not terminate at ~1e308.
constexpr double kMaxCoordinate = 1e3;  // [m]

template <class T>
bool all_below(const std::vector<T>& v, std::size_t bound) {
  return std::all_of(v.begin(), v.end(), [bound](T x) { return static_cast<std::size_t>(x) < bound; });
}

bool all_finite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

// CSR offsets over `groups` groups into `entries` entries.
bool valid_csr(const std::vector<std::uint32_t>& start, std::size_t groups, std::size_t entries) {
  if (start.size() != groups + 1 || start.front() != 0 || start.back() != entries) return false;
  return std::is_sorted(start.begin(), start.end());
}

std::string check_particles(const ParticleStore& p, std::size_t id_limit) {
  const std::size_t n = p.size(), m = p.extended_size();
  if (m < n) return "fewer pebble positions than pebbles";
  for (const auto* v : {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz, &p.radius, &p.elastic_compliance,
                        &p.shear_compliance, &p.mass})
    if (v->size() != m || !all_finite(*v)) return "pebble arrays (owned and ghosts) disagree in size or hold non-finite values";
  if (p.owner.size() != m) return "ghost owner array has the wrong size";
  for (const auto* v : {&p.fx, &p.fy, &p.fz, &p.tx, &p.ty, &p.tz, &p.density, &p.youngs_modulus, &p.poisson_ratio,
                        &p.crush_energy})
    if (v->size() != n || !all_finite(*v)) return "per-pebble arrays disagree in size or hold non-finite values";
  for (std::size_t i = 0; i < m; ++i) {
    if (i < n ? p.owner[i] != i : p.owner[i] >= n) return fmt::format("entry {} has owner {}", i, p.owner[i]);
    if (!(p.radius[i] > 0) || !(p.mass[i] > 0)) return fmt::format("entry {} has a non-positive radius or mass", i);
    if (std::fabs(p.x[i]) > kMaxCoordinate || std::fabs(p.y[i]) > kMaxCoordinate || std::fabs(p.z[i]) > kMaxCoordinate)
      return fmt::format("entry {} lies more than {} m from the origin", i, kMaxCoordinate);
  }
  for (std::size_t i = 0; i < n; ++i)
    if (!(p.youngs_modulus[i] > 0) || !(p.density[i] > 0) || !(p.poisson_ratio[i] > -1.0 && p.poisson_ratio[i] < 0.5))
      return fmt::format("pebble {} has a non-physical modulus, density or Poisson ratio", i);
  if (!all_below(p.id, id_limit)) return fmt::format("a pebble id is not below {}", id_limit);
  std::vector<std::uint32_t> ids(p.id);
  std::sort(ids.begin(), ids.end());
  if (std::adjacent_find(ids.begin(), ids.end()) != ids.end()) return "two pebbles share an id";
  return {};
}

template <class Contacts>
std::string check_contact_arrays(const Contacts& c, std::size_t count, const char* what) {
  for (const auto* v : {&c.shear_x, &c.shear_y, &c.shear_z, &c.force_x, &c.force_y, &c.force_z, &c.overlap, &c.arm_x,
                        &c.arm_y, &c.arm_z})
    if (v->size() != count || !all_finite(*v)) return fmt::format("{} arrays disagree in size or hold non-finite values", what);
  if constexpr (std::is_same_v<Contacts, WallContacts>)
    if (c.normal_force.size() != count || !all_finite(c.normal_force))
      return fmt::format("{} arrays disagree in size or hold non-finite values", what);
  for (const auto* v : {&c.roll_x, &c.roll_y, &c.roll_z})
    if ((v->size() != count && !v->empty()) || !all_finite(*v)) return fmt::format("{} rolling arrays have the wrong size", what);
  return {};
}

std::string check_history(const HistorySnapshot& h, std::size_t id_limit, std::size_t n_walls) {
  const auto groups = [](const std::vector<std::uint32_t>& start) { return start.empty() ? 0 : start.size() - 1; };
  if (groups(h.pair_start) > id_limit || groups(h.wall_start) > id_limit) return "contact history covers more ids than pebbles";
  if (!h.pair_start.empty() && !valid_csr(h.pair_start, groups(h.pair_start), h.pair_other.size()))
    return "contact history offsets are inconsistent";
  if (!h.wall_start.empty() && !valid_csr(h.wall_start, groups(h.wall_start), h.wall_index.size()))
    return "wall history offsets are inconsistent";
  const std::size_t p = h.pair_other.size(), w = h.wall_index.size();
  if (h.pair_sx.size() != p || h.pair_sy.size() != p || h.pair_sz.size() != p || !all_below(h.pair_other, id_limit) ||
      !all_finite(h.pair_sx) || !all_finite(h.pair_sy) || !all_finite(h.pair_sz))
    return "contact history entries are inconsistent";
  if (h.wall_sx.size() != w || h.wall_sy.size() != w || h.wall_sz.size() != w || !all_below(h.wall_index, n_walls) ||
      !all_finite(h.wall_sx) || !all_finite(h.wall_sy) || !all_finite(h.wall_sz))
    return "wall history entries are inconsistent";
  return {};
}

}  // namespace

std::string validate_state(const SimulationState& s, std::size_t id_limit) {
  const ParticleStore& p = s.particles;
  if (auto e = check_particles(p, id_limit); !e.empty()) return e;
  const std::size_t n = p.size(), m = p.extended_size();
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(s.domain.lo[a]) || !std::isfinite(s.domain.hi[a]) || !(s.domain.lo[a] < s.domain.hi[a]) ||
        std::fabs(s.domain.lo[a]) > kMaxCoordinate || std::fabs(s.domain.hi[a]) > kMaxCoordinate)
      return fmt::format("box axis {} has bounds {} .. {}", a, s.domain.lo[a], s.domain.hi[a]);
  for (const auto& w : s.walls) {
    const double norm = std::sqrt(w.normal.x * w.normal.x + w.normal.y * w.normal.y + w.normal.z * w.normal.z);
    if (!(std::fabs(norm - 1.0) < 1e-6) || !std::isfinite(w.offset) || !std::isfinite(w.velocity) || !(w.E_Pa > 0) ||
        !std::isfinite(w.E_Pa) || !(w.poisson_ratio > -1.0 && w.poisson_ratio < 0.5) || !(w.friction >= 0) ||
        !std::isfinite(w.friction))
      return "wall '" + w.name.substr(0, 40) + "' has a non-unit normal or non-physical values";
  }
  const auto& st = s.settings;
  if (!(st.timestep_s > 0) || !std::isfinite(st.timestep_s) || !(st.skin_m > 0) || !std::isfinite(st.skin_m) ||
      !std::isfinite(st.forces.friction) || !std::isfinite(st.forces.damping_factor) ||
      !std::isfinite(st.forces.rolling_friction) || !std::isfinite(st.forces.gravity_z) ||
      !(st.forces.local_damping >= 0.0 && st.forces.local_damping < 1.0))
    return "settings hold a non-positive or non-finite time step, skin or force parameter";
  if (!std::isfinite(s.time) || !std::isfinite(s.max_displacement2)) return "clock or displacement is not finite";
  if (!(s.affine_closing_m >= 0) || !std::isfinite(s.affine_closing_m) || !(s.list_reach_m >= 0) || !std::isfinite(s.list_reach_m))
    return "the affine rescale's bounds are negative or not finite";

  const std::size_t n_pairs = s.pairs.size();
  if (s.pairs.second.size() != n_pairs) return "pair lists disagree in size";
  if (auto e = check_contact_arrays(s.pairs, n_pairs, "pair"); !e.empty()) return e;
  if (!all_below(s.pairs.first, n) || !all_below(s.pairs.second, m)) return "a pair refers to a pebble that does not exist";
  if (!std::is_sorted(s.pairs.first.begin(), s.pairs.first.end())) return "the pair list is not sorted by its first pebble";
  const std::size_t n_wc = s.wall_contacts.size();
  if (s.wall_contacts.wall.size() != n_wc) return "wall contact lists disagree in size";
  if (auto e = check_contact_arrays(s.wall_contacts, n_wc, "wall contact"); !e.empty()) return e;
  if (!all_below(s.wall_contacts.pebble, n) || !all_below(s.wall_contacts.wall, s.walls.size()))
    return "a wall contact refers to a pebble or wall that does not exist";
  if (!s.force_rebuild) {
    // The next step reuses the lists: their gather tables must cover every pebble.
    if (!valid_csr(s.pairs.gather_start, n, n_pairs) || s.pairs.gather_index.size() != n_pairs ||
        !all_below(s.pairs.gather_index, n_pairs))
      return "pair gather table is inconsistent";
    if (!valid_csr(s.wall_contacts.gather_start, n, n_wc) || s.wall_contacts.gather_index.size() != n_wc ||
        !all_below(s.wall_contacts.gather_index, n_wc))
      return "wall contact gather table is inconsistent";
    if (s.wall_offset0.size() != s.walls.size() || !all_finite(s.wall_offset0)) return "wall reference offsets are inconsistent";
    if (s.ghost_offsets.size() != m - n) return "ghost offsets do not match the ghosts";
  }
  for (const auto& o : s.ghost_offsets)
    for (auto c : o)
      if (c < -2 || c > 2) return "a ghost image offset is out of range";
  if (s.x0.size() != n || s.y0.size() != n || s.z0.size() != n || !all_finite(s.x0) || !all_finite(s.y0) || !all_finite(s.z0))
    return "rebuild reference positions do not match the pebbles";
  if (!s.wall_loads.empty() && s.wall_loads.size() != s.walls.size()) return "wall loads do not match the walls";
  if (s.pending_history)
    if (auto e = check_history(*s.pending_history, id_limit, s.walls.size()); !e.empty()) return e;
  return {};
}

}  // namespace pebbledem::dem
