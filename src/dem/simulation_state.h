#pragma once
// Everything a Simulation carries from one step to the next, as plain data: the pebbles (owned and
// ghosts, in the engine's internal order, with the forces and torques of the last step), walls,
// box, settings, the Verlet lists with their tangential history and last per-contact results, the
// rebuild reference, clock and counters. A checkpoint stores this, so a restored run needs no
// neighbour rebuild and no force evaluation: it continues bit for bit as the run that saved it,
// and checkpoints taken at any step (or wall-clock instant) leave the results unchanged.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "dem/simulation.h"

namespace pebbledem::dem {

struct SimulationState {
  ParticleStore particles;
  Domain domain;
  std::vector<PlaneWall> walls;
  SimulationSettings settings;
  PairContacts pairs;
  WallContacts wall_contacts;
  std::vector<ImageOffset> ghost_offsets;
  std::vector<WallLoad> wall_loads;
  std::optional<HistorySnapshot> pending_history;  // set between a removal of pebbles and the rebuild
  std::vector<double> x0, y0, z0;                  // positions at the last rebuild
  std::vector<double> wall_offset0;
  std::array<double, 3> length0{};
  double max_displacement2 = 0;
  double affine_closing_m = 0, list_reach_m = 0;  // Simulation::rescale_periodic_axis
  bool force_rebuild = true;
  double time = 0;
  std::uint64_t steps = 0, rebuilds = 0;
  PhaseTimes times;
};

inline SimulationState save_state(const Simulation& sim) {
  SimulationState s;
  sim.save_state(s);
  return s;
}

// A state without neighbour lists (parallel/state_transfer.h gathers one from a run split between
// MPI ranks): force_rebuild set, a pending contact history, no contacts, no ghosts, and a rebuild
// reference for every pebble. The restoring constructor rebuilds its lists at once, without
// wrapping periodic positions or resetting the reference, so the run goes on bit for bit. (After
// remove_particles the reference still has the old size: that state takes a full rebuild.)
bool is_list_free(const SimulationState& state);
// Makes a state with lists (a serial run's checkpoint) list-free: the touching contacts' springs
// become the pending history (or the pending history stays, after a removal), lists and ghosts
// go. A Simulation made from it rebuilds the same lists with the same springs, as one made from
// the state itself does at its next rebuild. False (nothing changed) when the rebuild reference
// does not match the pebbles (a state saved right after pebbles were removed).
bool make_list_free(SimulationState& state);

// Checks that a state (read from a file) can be stepped without reading out of bounds, looping
// or allocating without bound: array sizes agree, every index points inside its array, CSR
// offsets are monotone, values are finite and physical, ids are unique and below `id_limit`.
// Returns the first problem found, or an empty string.
std::string validate_state(const SimulationState& state, std::size_t id_limit);

}  // namespace pebbledem::dem
