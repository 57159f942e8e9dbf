#pragma once
// The run configuration, in SI units. Defaults are the paper's bed A.1 (Van Lew et al. 2015 §3.4):
// 8,000 Li4SiO4 pebbles of R = 0.25 mm, E = 90 GPa, mu = 0.2, walls at x = +-20 R, periodic
// y = +-15 R, a bottom wall, loaded to 6 MPa and unloaded. Read from TOML by io/config_reader.h;
// every key is documented in docs/config.md.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace pebbledem::scenario {

enum class RadiusDistribution { constant, gaussian };
enum class ModulusDistribution { constant, classes, continuous };
enum class PackMethod { compaction, pour };
enum class LoadMode { cycle, servo, none };
enum class CrushResponse { none, remove, soften };

struct BedConfig {
  std::size_t n_pebbles = 8000;
  double radius_m = 0.25e-3;
  RadiusDistribution radius_distribution = RadiusDistribution::constant;
  double radius_sigma_m = 0.25e-3 / 15.0;  // Gaussian sigma (paper: R/15); cut at +-3 sigma
  double half_width_x_m = 20 * 0.25e-3;    // side walls at x = +-half_width_x
  double half_width_y_m = 15 * 0.25e-3;    // periodic at y = +-half_width_y
  bool periodic_x = false;                 // true replaces the x walls by periodic boundaries
};

struct MaterialConfig {
  std::string preset = "li4sio4";
  double E_bulk_Pa = 90e9;  // the kappa = 1 reference
  double poisson_ratio = 0.24;
  double density_kg_m3 = 2400.0;
};

// Each pebble's Young's modulus: constant (set A), N classes at random (set B), or one value per
// pebble drawn from a Weibull distribution of kappa = E / E_bulk.
struct ModulusConfig {
  ModulusDistribution distribution = ModulusDistribution::constant;
  double E_Pa = 90e9;              // constant modulus (set A)
  double weibull_shape = 1.6;      // of E (paper set B: shape 1.6 ...)
  double weibull_scale_Pa = 0.0;   // ... and either the scale
  double weibull_mean_Pa = 49e9;   // ... or the mean (paper: 49 GPa); used when the scale is 0
  std::size_t classes = 10;
  double truncate_kappa = 1.0;     // no pebble stiffer than the bulk (0 disables truncation)
  std::string from_fit;            // a `pebbledem fit` summary.json: overrides shape and scale
};

// Each pebble's lab strain energy at crush W.
struct StrengthConfig {
  double weibull_shape = 2.81;       // KIT Li4SiO4 0.5 mm data (physics-notes 9.1)
  double weibull_scale_J = 23.5e-6;
  std::string from_fit;
  std::string lab_energy_per_contact = "total";  // "total" (paper) or "half"
  std::size_t draws = 200;                       // repeated W draws for the crush prediction
  CrushResponse during_loading = CrushResponse::none;
  double softened_modulus_Pa = 1e3;  // Annabattula et al. 2012: E reduced to 1 kPa
};

struct ContactConfig {
  double friction = 0.2;        // pebble-pebble Coulomb coefficient
  double wall_friction = 0.2;   // pebble-wall
  double restitution = 0.1;     // Van Lew's LIGGGHTS decks; LIGGGHTS needs 0.05 < e <= 1
  double rolling_friction = 0.0;  // constant directional torque model, off by default
  bool limit_force = false;     // clip attractive normal force (LIGGGHTS limitForce), off as LIGGGHTS
};

struct WallConfig {
  double E_Pa = 220e9;  // steel, as the paper
  double poisson_ratio = 0.30;
};

struct PackConfig {
  PackMethod method = PackMethod::compaction;
  double target_packing_fraction = 0.63;
  double insertion_expansion = 2.5;         // y extent of the insertion volume / final y extent
  double compaction_time_s = 2e-3;          // time over which the periodic y extent shrinks
  double jamming_stress_Pa = 1e3;           // the compaction lid backs off above this stress
  // The lid's top speed, both ways. The compaction overshoots the jamming stress by four orders
  // (15-19 MPa for bed A.1) and the lid backs off at this speed, which sets most of the relaxation
  // under the lid; a faster lid chatters on the bed's top layer once it is there (docs/performance.md).
  double lid_speed_m_s = 0.05;
  double kinetic_energy_per_pebble_J = 1e-12;  // relaxation ends below this mean kinetic energy
  double max_relaxation_time_s = 0.05;
  // Non-viscous damping of the packing's dynamics (dem::ForceSettings::local_damping): 0, off, keeps
  // the paper beds' packings; about 0.3-0.7 (PFC's default 0.7, Yade's scripts 0.2-0.4) brings a
  // large bed to rest in far fewer steps (docs/performance.md).
  double local_damping = 0.0;
  // The compaction's affine shrink of y as strain, not displacement, in the Verlet criterion
  // (dem::Simulation::rescale_periodic_axis): a list rebuild every few hundred steps instead of
  // every 12 (bed A.1) or every step (a 750 R period); false keeps the paper beds' packings' bits.
  bool affine_neighbor_reference = false;
  std::uint64_t seed = 1;
};

struct LoadConfig {
  LoadMode mode = LoadMode::cycle;
  double max_stress_Pa = 6e6;
  double platen_velocity_m_s = 0.02;
  double seating_stress_Pa = 5e3;    // strain counts from this platen stress, as lab oedometers
  // ... from its last upward crossing before the stress reaches this multiple of it (seating.h)
  double seating_confirm_factor = 2.0;
  double servo_stress_Pa = 6e6;      // servo mode target
  double servo_gain_m_s_Pa = 0.0;    // 0: derived from the bed's stiffness estimate
  double hold_time_s = 1e-3;         // servo mode duration
  double duration_s = 0.0;           // mode "none": plain simulated time
};

struct TimeConfig {
  double timestep_s = 0.0;      // 0: derived from Rayleigh and Hertz estimates x safety factor
  double safety_factor = 0.2;
  double gravity_m_s2 = 9.81;   // along -z
  double skin_fraction = 0.2;   // Verlet skin / mean radius
  // Numerical guard: an overlap above this fraction of the smaller radius stops the run (a time
  // step too large or a platen too fast). 10 %: set-B pebbles of 2 GPa reach 5 % at 6 MPa.
  double max_overlap_fraction = 0.1;
  // Stability of the loaded contact network (dem/network_stability.h): every this many steps of a
  // loading programme the step is set to min(the a-priori step, stability_safety_factor x the
  // critical step of the current contacts). 0 switches it off. Only for a derived step
  // (timestep_s = 0); a step set by the user is kept and a warning printed if it is unstable.
  std::size_t stability_check_steps = 1000;
  double stability_safety_factor = 0.8;
};

struct OutputConfig {
  std::size_t stress_rows = 400;    // rows of stress_strain.csv over a loading cycle (approx.)
  std::size_t vtu_snapshots = 5;    // particles_*.vtu over the run (0: none)
  double checkpoint_interval_s = 600.0;  // wall-clock seconds between checkpoints (0: none)
};

// A run split between MPI ranks (mpirun -np N pebbledem run ...; docs/scaling.md). Changes only
// the speed, never the results, so it is left out of the configuration hash a resume checks.
struct ParallelConfig {
  // What the sub-domain boundaries balance (parallel/decomposition.h: LoadBalance): "time", each
  // rank's measured force and integration seconds (a pebble weighs what one costs its rank), or
  // "count", its pebbles.
  enum class BalanceBy { time, count };
  BalanceBy balance = BalanceBy::time;
  // The boundaries move when the largest rank's share passes this multiple of the mean: 1.05 = 5 %
  // more than the average rank (checked at every neighbour-list rebuild).
  double max_imbalance = 1.05;
  // Sub-domains per axis (as LAMMPS's `processors`): 0 = chosen from the rank count and the box
  // shape, the least face area between sub-domains (docs/scaling.md). Their product must be the
  // rank count where all three are given.
  int grid_x = 0, grid_y = 0, grid_z = 0;
  // Whether a periodic axis may be split when the grid is chosen (a periodic axis given in grid_*
  // is split as asked).
  bool split_periodic = true;
  // Steps per time block (dem/time_blocks.h: a bed larger than the caches stepped several steps
  // per sweep; one thread, no split): 0 = auto (16 from 40,000 pebbles, none below), 1 = none.
  std::size_t time_blocks = 0;
};

struct RunConfig {
  std::string source;  // file the config came from (for messages and summary.json)
  BedConfig bed;
  MaterialConfig material;
  ModulusConfig modulus;
  StrengthConfig strength;
  ContactConfig contact;
  WallConfig walls;
  PackConfig pack;
  LoadConfig load;
  TimeConfig time;
  OutputConfig output;
  ParallelConfig parallel;
};

}  // namespace pebbledem::scenario
