#include "analysis/bed_sample.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/exact_sum.h"
#include "dem/pair_normal_force.h"

namespace pebbledem::analysis {

double OedometerFrame::side_area_m2(double height) const { return side_length_m * height; }

namespace {
double kinetic_term(const dem::ParticleStore& s, std::size_t i) {
  const double inertia = 1.0 / dem::inverse_inertia(s.mass[i], s.radius[i]);
  return 0.5 * s.mass[i] * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i] + s.vz[i] * s.vz[i]) +
         0.5 * inertia * (s.wx[i] * s.wx[i] + s.wy[i] * s.wy[i] + s.wz[i] * s.wz[i]);
}
}  // namespace

double kinetic_energy(const dem::ParticleStore& s) {
  ExactSum energy;
  for (std::size_t i = 0; i < s.size(); ++i) energy.add(kinetic_term(s, i));
  return energy.value();
}

double kinetic_energy(const dem::Simulation& sim) {
  const auto& s = sim.particles();
  ExactSum energy[1];
  for (std::size_t i = 0; i < s.size(); ++i) energy[0].add(kinetic_term(s, i));
  if (auto* exchange = sim.exchange()) exchange->sum(energy, {});
  return energy[0].value();
}

BedSample sample_bed(const dem::Simulation& sim, const OedometerFrame& frame) {
  sim.require_settled("analysis::sample_bed");
  const auto& s = sim.particles();
  const auto& pairs = sim.pair_contacts();
  const auto& walls = sim.walls();
  const auto& loads = sim.wall_loads();
  dem::SubdomainExchange* exchange = sim.exchange();
  BedSample b;
  b.time_s = sim.time();
  const double bottom_z = frame.bottom >= 0 ? walls[frame.bottom].offset : 0.0;
  double top_z = 0;
  if (frame.platen >= 0 && walls[frame.platen].active) {
    top_z = -walls[frame.platen].offset;  // platen normal is -z: plane -z = offset
  } else {
    for (std::size_t i = 0; i < s.size(); ++i) top_z = std::max(top_z, s.z[i] + s.radius[i]);
    if (exchange) top_z = exchange->max(top_z);
  }
  b.platen_position_m = top_z;
  const double height = top_z - bottom_z;
  const double area = frame.area_m2;
  const double volume = area * height;
  if (frame.platen >= 0 && static_cast<std::size_t>(frame.platen) < loads.size()) b.platen_stress_Pa = loads[frame.platen].normal / area;
  if (frame.bottom >= 0 && static_cast<std::size_t>(frame.bottom) < loads.size()) b.bottom_stress_Pa = loads[frame.bottom].normal / area;
  double side_normal = 0, side_shear = 0;
  const std::vector<dem::Vec3> shear = sim.wall_shear_loads();  // collective, as the sums below
  for (int w : frame.side_walls)
    if (static_cast<std::size_t>(w) < loads.size()) side_normal += loads[w].normal, side_shear += std::fabs(shear[w].z);
  const double side_area = frame.side_area_m2(height);
  if (side_area > 0) b.side_wall_stress_Pa = side_normal / side_area, b.side_wall_shear_Pa = side_shear / side_area;

  // Love-Weber: sigma = (1/V) [sum over pairs f (x) l + sum over wall contacts f (x) r n]. Sums 0-5:
  // the tensor, 6: touching pair normal forces, 7: pebble volume, 8: kinetic energy.
  std::array<ExactSum, 9> sum;
  const auto add = [&](double fx, double fy, double fz, double lx, double ly, double lz) {
    sum[0].add(fx * lx), sum[1].add(fy * ly), sum[2].add(fz * lz);
    sum[3].add(0.5 * (fx * ly + fy * lx)), sum[4].add(0.5 * (fx * lz + fz * lx)), sum[5].add(0.5 * (fy * lz + fz * ly));
  };
  double force_max = 0;
  std::uint64_t count[2] = {0, s.size()};  // touching pairs, pebbles
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    if (!dem::pair_touching(pairs, k)) continue;
    const std::size_t i = pairs.first[k], j = pairs.second[k];
    if (!pair_counted_here(s, i, j)) continue;
    add(pairs.force_x[k], pairs.force_y[k], pairs.force_z[k], s.x[i] - s.x[j], s.y[i] - s.y[j], s.z[i] - s.z[j]);
    if (const double fn = dem::pair_normal_force(s, pairs, k); fn > 0) {
      ++count[0];
      sum[6].add(fn);
      force_max = std::max(force_max, fn);
    }
  }
  const auto& wc = sim.wall_contacts();
  for (std::size_t k = 0; k < wc.size(); ++k) {
    if (wc.normal_force[k] == 0.0) continue;
    const auto& n = walls[wc.wall[k]].normal;
    const double r = s.radius[wc.pebble[k]];
    add(wc.force_x[k], wc.force_y[k], wc.force_z[k], r * n.x, r * n.y, r * n.z);
  }
  for (std::size_t i = 0; i < s.size(); ++i) {
    sum[7].add(4.0 / 3.0 * std::numbers::pi * std::pow(s.radius[i], 3));
    sum[8].add(kinetic_term(s, i));
  }
  if (exchange) {
    exchange->sum(sum, count);
    force_max = exchange->max(force_max);
  }
  for (int c = 0; c < 6; ++c) b.stress_Pa[static_cast<std::size_t>(c)] = volume > 0 ? sum[static_cast<std::size_t>(c)].value() / volume : sum[static_cast<std::size_t>(c)].value();
  const std::uint64_t touching = count[0], pebbles = count[1];
  b.contacts = touching;
  b.coordination_number = pebbles ? 2.0 * static_cast<double>(touching) / static_cast<double>(pebbles) : 0.0;
  b.mean_contact_force_N = touching ? sum[6].value() / static_cast<double>(touching) : 0.0;
  b.max_contact_force_N = force_max;
  b.packing_fraction = volume > 0 ? sum[7].value() / volume : 0.0;
  b.kinetic_energy_J = sum[8].value();
  return b;
}

namespace {

// The touching contacts as records: every pair `take(first, second)` accepts, every wall contact
// `take_wall(pebble)` accepts.
template <class Take, class TakeWall>
std::vector<ContactRecord> contact_records(const dem::Simulation& sim, Take&& take, TakeWall&& take_wall) {
  const auto& s = sim.particles();
  const auto& pairs = sim.pair_contacts();
  const auto& wc = sim.wall_contacts();
  // Counted first: grown by doubling, the records (then 88 B a contact) held up to three times their
  // size while the last growth copied them, the largest peak of a run's memory at the stress
  // peak (docs/performance.md, "A run's memory").
  std::size_t count = 0;
  for (std::size_t k = 0; k < pairs.size(); ++k)
    count += dem::pair_normal_force(s, pairs, k) > 0.0 && take(pairs.first[k], pairs.second[k]);
  for (std::size_t k = 0; k < wc.size(); ++k) count += wc.normal_force[k] > 0.0 && take_wall(wc.pebble[k]);
  std::vector<ContactRecord> out;
  out.reserve(count);
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const double fn = dem::pair_normal_force(s, pairs, k);
    if (!(fn > 0.0)) continue;
    const std::size_t i = pairs.first[k], j = pairs.second[k];
    if (!take(i, j)) continue;
    const double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j], dz = s.z[i] - s.z[j];
    const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double ftx = pairs.force_x[k] - fn * dx / d, fty = pairs.force_y[k] - fn * dy / d, ftz = pairs.force_z[k] - fn * dz / d;
    ContactRecord r;
    // i < j: the same record whichever pebble the list holds first (the values are symmetric).
    r.i = std::min(s.pebble_id(i), s.pebble_id(j));
    r.j = std::max(s.pebble_id(i), s.pebble_id(j));
    r.normal_force_N = fn;
    r.tangential_force_N = std::sqrt(ftx * ftx + fty * fty + ftz * ftz);
    r.overlap_m = s.radius[i] + s.radius[j] - d;
    r.E_star_Pa = 1.0 / (s.elastic_compliance[i] + s.elastic_compliance[j]);
    r.R_star_m = s.radius[i] * s.radius[j] / (s.radius[i] + s.radius[j]);
    out.push_back(std::move(r));
  }
  const auto& walls = sim.walls();
  for (std::size_t k = 0; k < wc.size(); ++k) {
    if (!(wc.normal_force[k] > 0.0) || !take_wall(wc.pebble[k])) continue;
    const std::size_t i = wc.pebble[k];
    const auto& w = walls[wc.wall[k]];
    const double fn = wc.normal_force[k];
    const double ftx = wc.force_x[k] - fn * w.normal.x, fty = wc.force_y[k] - fn * w.normal.y, ftz = wc.force_z[k] - fn * w.normal.z;
    ContactRecord r;
    r.i = s.id[i];
    r.wall = wc.wall[k];
    r.normal_force_N = fn;
    r.tangential_force_N = std::sqrt(ftx * ftx + fty * fty + ftz * ftz);
    r.overlap_m = s.radius[i] - w.distance(s.x[i], s.y[i], s.z[i]);
    r.E_star_Pa = 1.0 / (s.elastic_compliance[i] + w.elastic_compliance());
    r.R_star_m = s.radius[i];
    out.push_back(std::move(r));
  }
  sort_contact_records(out);
  return out;
}

}  // namespace

std::vector<ContactRecord> touching_contacts(const dem::Simulation& sim) {
  sim.require_settled("analysis::touching_contacts");
  const auto& s = sim.particles();
  return contact_records(sim, [&](std::size_t i, std::size_t j) { return pair_counted_here(s, i, j); }, [](std::size_t) { return true; });
}

std::vector<ContactRecord> touching_contacts(const dem::Simulation& sim, std::uint32_t id_begin, std::uint32_t id_end, bool walls) {
  sim.require_settled("analysis::touching_contacts");
  const auto& s = sim.particles();
  const auto in_range = [&](std::uint32_t id) { return id >= id_begin && id < id_end; };
  return contact_records(
      sim,
      [&](std::size_t i, std::size_t j) {
        return !walls && in_range(std::min(s.pebble_id(i), s.pebble_id(j))) && pair_counted_here(s, i, j);
      },
      [&](std::size_t i) { return walls && in_range(s.id[i]); });
}

std::vector<ContactRecord> contacts_of_owned_pebbles(const dem::Simulation& sim) {
  sim.require_settled("analysis::contacts_of_owned_pebbles");
  const auto& s = sim.particles();
  return contact_records(sim, [&](std::size_t i, std::size_t j) { return s.is_local(i) || s.is_local(j); },
                         [](std::size_t) { return true; });
}

void sort_contact_records(std::vector<ContactRecord>& records) {
  std::sort(records.begin(), records.end(), [](const ContactRecord& a, const ContactRecord& b) {
    const bool wall_a = a.j < 0, wall_b = b.j < 0;  // pebble pairs first
    if (wall_a != wall_b) return wall_b;
    if (a.i != b.i) return a.i < b.i;
    return wall_a ? a.wall < b.wall : a.j < b.j;
  });
}

std::vector<std::string> wall_names(const dem::Simulation& sim) {
  std::vector<std::string> names;
  for (const auto& w : sim.walls()) names.push_back(w.name);
  return names;
}

}  // namespace pebbledem::analysis
