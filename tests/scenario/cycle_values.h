#pragma once
// What a loading cycle gives, as one array of doubles, for the tests that compare two ways of
// running it bit for bit (the look-ahead, time blocks): every row and the peak, then the final
// pebbles in id order.
#include <cstring>
#include <vector>

#include "dem/particles.h"
#include "scenario/compression.h"

namespace pebbledem::scenes {

struct CycleValues : scenario::CompressionObserver {
  std::vector<double> v;
  void add(const scenario::CompressionSample& s) {
    const auto& b = s.bed;
    v.insert(v.end(), {b.time_s, b.platen_position_m, b.platen_stress_Pa, b.bottom_stress_Pa, b.side_wall_stress_Pa,
                       b.packing_fraction, b.coordination_number, b.mean_contact_force_N, b.max_contact_force_N,
                       b.kinetic_energy_J, s.strain, s.crushed_fraction});
    v.insert(v.end(), b.stress_Pa.begin(), b.stress_Pa.end());
  }
  void on_sample(const scenario::CompressionSample& s) override { add(s); }
  void on_peak(const dem::Simulation&, const scenario::CompressionSample& s) override { add(s); }
  // Every pebble's position, velocity, spin, force and torque terms, in id order.
  void add_pebbles(const dem::ParticleStore& s) {
    std::vector<std::size_t> at(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) at[s.id[i]] = i;
    for (std::size_t id = 0; id < s.size(); ++id)
      for (const auto* a : {&s.x, &s.y, &s.z, &s.vx, &s.vy, &s.vz, &s.wx, &s.wy, &s.wz, &s.fx, &s.fz, &s.tx}) v.push_back((*a)[at[id]]);
  }
};

// Values whose bits differ (all of them if the counts do).
inline std::size_t differing_bits(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return a.size() > b.size() ? a.size() : b.size();
  std::size_t d = 0;
  for (std::size_t k = 0; k < a.size(); ++k) d += std::memcmp(&a[k], &b[k], sizeof(double)) != 0;
  return d;
}

}  // namespace pebbledem::scenes
