#pragma once
// The paper's crush criterion (Van Lew et al. 2015, Eq. 4-7): the lab strain energy at crush W,
// equated with the energy of one Hertz contact in the bed, gives a critical bed contact force.
#include <cmath>

namespace pebbledem::physics {

// C = (4/3)(15/8)^(3/5) = 1.94419...
inline double crush_constant() { return (4.0 / 3.0) * std::pow(15.0 / 8.0, 0.6); }

// Eq. 6: the critical overlap delta_c = [15 W / (8 E* sqrt(R*))]^(2/5).
inline double critical_overlap(double E_star, double R_star, double strain_energy) {
  return std::pow(15.0 * strain_energy / (8.0 * E_star * std::sqrt(R_star)), 0.4);
}

// Eq. 7: F_c = C E*^(2/5) R*^(1/5) W^(3/5), for a contact's E*, R* and a pebble's W (joules).
inline double critical_contact_force(double E_star, double R_star, double strain_energy) {
  return crush_constant() * std::pow(E_star, 0.4) * std::pow(R_star, 0.2) * std::pow(strain_energy, 0.6);
}

// How much of the lab energy one bed contact gets. The paper equates the whole lab energy with one
// bed contact ("total"); the lab test loads the pebble through two anvil contacts ("half").
enum class LabEnergyPerContact { total, half };
inline double bed_contact_energy(double lab_strain_energy, LabEnergyPerContact convention) {
  return convention == LabEnergyPerContact::half ? 0.5 * lab_strain_energy : lab_strain_energy;
}

}  // namespace pebbledem::physics
