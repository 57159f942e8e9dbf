#pragma once
// Small scenes for the validation tests: a helper that builds a Simulation from a few pebbles,
// and runs it until a condition, so each test states only its physics.
#include <omp.h>

#include <cmath>
#include <functional>
#include <vector>

#include "dem/simulation.h"
#include "physics/damping.h"

namespace pebbledem::scenes {

struct SceneOptions {
  double friction = 0.0;
  double restitution = 1.0;
  double gravity_z = 0.0;
  double timestep_s = 1e-8;
  double skin_m = 1e-4;
  double rolling_friction = 0.0;
  double local_damping = 0.0;
};

inline dem::Simulation make_scene(dem::ParticleStore particles, std::vector<dem::PlaneWall> walls,
                                  const SceneOptions& o, dem::Domain domain = {}) {
  dem::SimulationSettings settings;
  settings.forces.friction = o.friction;
  settings.forces.damping_factor = physics::damping_factor(o.restitution);
  settings.forces.gravity_z = o.gravity_z;
  settings.forces.rolling_friction = o.rolling_friction;
  settings.forces.local_damping = o.local_damping;
  settings.timestep_s = o.timestep_s;
  settings.skin_m = o.skin_m;
  if (domain.hi == domain.lo) domain.lo = {-1, -1, -1}, domain.hi = {1, 1, 1};
  return dem::Simulation(std::move(particles), domain, std::move(walls), settings);
}

// Runs a scope with `n` OpenMP threads. The small validation scenes (one to a few hundred
// pebbles) gain nothing from threads, and on a loaded machine the fork/join of every parallel
// loop of every step costs more than the work (a 300-pebble run took 97 s on 2 threads of a
// shared 2-core machine against 3 s on one). Thread-count independence has its own test.
class ScopedThreads {
 public:
  explicit ScopedThreads(int n) : saved_(omp_get_max_threads()) { omp_set_num_threads(n); }
  ~ScopedThreads() { omp_set_num_threads(saved_); }
  ScopedThreads(const ScopedThreads&) = delete;
  ScopedThreads& operator=(const ScopedThreads&) = delete;

 private:
  int saved_;
};

// --- Vector algebra for the tests (small, so that each test reads as its physics) ---
inline dem::Vec3 operator+(dem::Vec3 a, dem::Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline dem::Vec3 operator-(dem::Vec3 a, dem::Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline dem::Vec3 operator*(double k, dem::Vec3 a) { return {k * a.x, k * a.y, k * a.z}; }
inline double dot(dem::Vec3 a, dem::Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline dem::Vec3 cross(dem::Vec3 a, dem::Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm(dem::Vec3 a) { return std::sqrt(dot(a, a)); }
inline dem::Vec3 unit(dem::Vec3 a) { return (1.0 / norm(a)) * a; }

inline dem::Vec3 position(const dem::ParticleStore& s, std::size_t i) { return {s.x[i], s.y[i], s.z[i]}; }
inline dem::Vec3 velocity(const dem::ParticleStore& s, std::size_t i) { return {s.vx[i], s.vy[i], s.vz[i]}; }
inline dem::Vec3 spin(const dem::ParticleStore& s, std::size_t i) { return {s.wx[i], s.wy[i], s.wz[i]}; }
inline void set_velocity(dem::ParticleStore& s, std::size_t i, dem::Vec3 v) { s.vx[i] = v.x, s.vy[i] = v.y, s.vz[i] = v.z; }
inline void set_spin(dem::ParticleStore& s, std::size_t i, dem::Vec3 w) { s.wx[i] = w.x, s.wy[i] = w.y, s.wz[i] = w.z; }

// --- Conserved quantities of the owned pebbles ---

// Translational plus rotational kinetic energy [J].
inline double kinetic_energy(const dem::ParticleStore& s) {
  double e = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    e += 0.5 * s.mass[i] * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i] + s.vz[i] * s.vz[i]);
    e += 0.5 / pebbledem::dem::inverse_inertia(s.mass[i], s.radius[i]) * (s.wx[i] * s.wx[i] + s.wy[i] * s.wy[i] + s.wz[i] * s.wz[i]);
  }
  return e;
}

// Hertz elastic energy (8/15) E* sqrt(R*) delta^(5/2) of every touching pair and pebble-wall
// contact, recomputed from the positions (ghost images included, as refreshed by the last step)
// and the materials, not from the engine's stored forces.
inline double elastic_energy(const dem::Simulation& sim) {
  const auto& s = sim.particles();
  const auto& pairs = sim.pair_contacts();
  double e = 0;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const std::size_t i = pairs.first[k], j = pairs.second[k];
    const double overlap = s.radius[i] + s.radius[j] - norm(position(s, i) - position(s, j));
    if (overlap <= 0) continue;
    const double E_star = 1.0 / (s.elastic_compliance[i] + s.elastic_compliance[j]);
    const double R_star = s.radius[i] * s.radius[j] / (s.radius[i] + s.radius[j]);
    e += (8.0 / 15.0) * E_star * std::sqrt(R_star) * std::pow(overlap, 2.5);
  }
  const auto& wc = sim.wall_contacts();
  for (std::size_t k = 0; k < wc.size(); ++k) {
    const std::size_t i = wc.pebble[k];
    const auto& w = sim.walls()[wc.wall[k]];
    const double overlap = s.radius[i] - w.distance(s.x[i], s.y[i], s.z[i]);
    if (overlap <= 0 || !w.active) continue;
    const double E_star = 1.0 / (s.elastic_compliance[i] + w.elastic_compliance());
    e += (8.0 / 15.0) * E_star * std::sqrt(s.radius[i]) * std::pow(overlap, 2.5);
  }
  return e;
}

inline dem::Vec3 linear_momentum(const dem::ParticleStore& s) {
  dem::Vec3 p;
  for (std::size_t i = 0; i < s.size(); ++i) p = p + s.mass[i] * velocity(s, i);
  return p;
}

// Orbital plus spin angular momentum about `origin` [kg m2/s].
inline dem::Vec3 angular_momentum(const dem::ParticleStore& s, dem::Vec3 origin) {
  dem::Vec3 l;
  for (std::size_t i = 0; i < s.size(); ++i)
    l = l + s.mass[i] * cross(position(s, i) - origin, velocity(s, i)) + (1.0 / pebbledem::dem::inverse_inertia(s.mass[i], s.radius[i])) * spin(s, i);
  return l;
}

// Largest speed of any owned pebble [m/s].
inline double max_speed(const dem::ParticleStore& s) {
  double v = 0;
  for (std::size_t i = 0; i < s.size(); ++i) v = std::max(v, norm(velocity(s, i)));
  return v;
}

}  // namespace pebbledem::scenes
