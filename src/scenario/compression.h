#pragma once
// Oedometric compression (Van Lew et al. 2015 §4): a top platen placed on the bed moves down at
// constant velocity until its stress reaches max_stress, then back until the stress is gone (one
// cycle); or it holds a target stress under servo control; or the scene simply runs for a time.
// Strain counts from a small seating stress (lab practice) and, in a second column, from first
// contact. Results stream to an observer (the CLI writes files; tests inspect numbers).
#include <cstdint>
#include <string>

#include "analysis/bed_sample.h"
#include "dem/simulation.h"
#include "scenario/config.h"
#include "scenario/progress.h"

namespace pebbledem::scenario {

struct CompressionSample {
  analysis::BedSample bed;
  double strain = 0;               // (H_seating - H) / H_seating
  double strain_from_contact = 0;  // (H_contact - H) / H_contact
  double inertial_number = 0;      // (v / H) d sqrt(rho / p) at the platen stress
  std::string phase;               // loading, unloading, holding, running
  double crushed_fraction = 0;     // pebbles crushed during loading / initial pebbles
};

class CompressionObserver {
 public:
  virtual ~CompressionObserver() = default;
  virtual void on_sample(const CompressionSample&) {}
  virtual void on_peak(const dem::Simulation&, const CompressionSample&) {}
  virtual void on_snapshot(const dem::Simulation&, std::size_t /*index*/) {}
};

struct CompressionResult {
  double bed_height_at_contact_m = 0;
  double bed_height_at_seating_m = 0;
  double peak_stress_Pa = 0;
  double strain_at_peak = 0;
  double strain_at_peak_from_contact = 0;
  double residual_strain = 0;
  double max_contact_force_N = 0;   // at peak
  double max_inertial_number = 0;   // loading branch, above the seating stress
  bool reached_peak = false;
  bool unloaded = false;
  CompressionSample peak;
  std::uint64_t steps = 0;
  double simulated_time_s = 0;
  double wall_time_s = 0;
  double particle_steps_per_s = 0;
  std::size_t crushed_pebbles = 0;  // during loading (strength.during_loading != none)
  std::size_t samples = 0;
  std::size_t snapshots = 0;
};

struct CompressionSetup {
  dem::Simulation simulation;
  analysis::OedometerFrame frame;
  std::string timestep_description;
};

// The bed box around a packing, the platen placed on the highest pebble, friction and gravity on.
CompressionSetup make_compression(const RunConfig& config, dem::ParticleStore particles);

CompressionResult run_compression(CompressionSetup& setup, const RunConfig& config, CompressionObserver& observer,
                                  ProgressReporter& progress);

}  // namespace pebbledem::scenario
