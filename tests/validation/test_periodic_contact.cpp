// Validation 6: a contact across a periodic boundary gives exactly the force of the same pair in
// the interior: bit for bit, at every step of an oblique, damped, frictional impact (stick, then
// slip, with spin), through neighbour rebuilds, a wrap of one pebble across the face in the middle
// of the contact (the pair's history then moves from a ghost pair to an owned pair, first and
// second possibly swapped), and across a face, an edge (two periodic axes) and a corner (three).
//
// Why bitwise is possible: the periodic axes are laid inside one binade, [2^-8, 2^-7) m, with a
// box length L = 2^-9 m. Every coordinate there, owned or ghost, is a multiple of the same ulp
// u = 2^-60 m, so x + L, x - L and the shift c = 2^-10 m between the two scenes are exact, and the
// two runs see the same coordinate differences, hence the same forces, velocities and (shifted)
// positions. Any asymmetry in the periodic treatment (a ghost's stale velocity or spin, a history
// lost or not flipped at a wrap, a double-counted image) shows as a difference; so does a normal
// or torque that is not exactly odd under swapping the pair.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include "dem/pair_normal_force.h"
#include "dem_test_scenes.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace validation_periodic_contact_test {

using namespace pebbledem;
using namespace pebbledem::scenes;
using dem::Vec3;

namespace {

constexpr double kLo = 0x1p-8 + 0x1p-11;  // 4.39 mm: lo - cutoff stays above 2^-8
constexpr double kL = 0x1p-9;            // 1.95 mm: hi + cutoff stays below 2^-7
constexpr double kShift = 0x1p-10;       // 0.98 mm: moves the pair to the middle of the box
constexpr double kR = 0.25e-3;

struct Snapshot {
  std::array<Vec3, 2> force, torque, velocity, spin;
  Vec3 separation;  // centre of id 0 minus centre of id 1, periodic axes reduced to (-L/2, L/2]
  Vec3 shear;       // tangential spring of id 0 relative to id 1
  double normal = 0;
};

Snapshot snapshot(const dem::Simulation& sim, const std::array<bool, 3>& periodic) {
  const auto& s = sim.particles();
  Snapshot out;
  std::array<std::size_t, 2> at{};
  for (std::size_t i = 0; i < s.size(); ++i) at[s.id[i]] = i;
  for (int k = 0; k < 2; ++k) {
    const std::size_t i = at[k];
    out.force[k] = {s.fx[i], s.fy[i], s.fz[i]};
    out.torque[k] = {s.tx[i], s.ty[i], s.tz[i]};
    out.velocity[k] = velocity(s, i);
    out.spin[k] = spin(s, i);
  }
  Vec3 d = position(s, at[0]) - position(s, at[1]);
  double* c[3] = {&d.x, &d.y, &d.z};
  for (int a = 0; a < 3; ++a)
    if (periodic[a]) {
      if (*c[a] > 0.5 * kL) *c[a] -= kL;
      if (*c[a] <= -0.5 * kL) *c[a] += kL;
    }
  out.separation = d;
  const auto& pc = sim.pair_contacts();
  for (std::size_t k = 0; k < pc.size(); ++k) {
    if (!dem::pair_touching(pc, k)) continue;
    const double sign = s.id[pc.first[k]] == 0 ? 1.0 : -1.0;
    out.shear = sign * Vec3{pc.shear_x[k], pc.shear_y[k], pc.shear_z[k]};
    out.normal = dem::pair_normal_force(s, pc, k);
  }
  return out;
}

struct RunLog {
  std::vector<Snapshot> steps;
  int touching = 0, sliding = 0, sticking = 0;
  int wraps_in_contact = 0;  // pebble 0 moved to the other side of the box while touching
  std::uint64_t rebuilds = 0;
};

// Pebble 0 at `a`, pebble 1 at `a - (2R + 10 nm) n`, drifting together (so that pebble 0 crosses
// the low faces during the contact in the boundary scene) and colliding obliquely with spin.
RunLog run(Vec3 a, Vec3 n, const std::array<bool, 3>& periodic, int steps) {
  dem::ParticleStore p;
  p.add(a, kR, 2400, 90e9, 0.24);
  p.add(a - (2 * kR + 1e-8) * n, kR, 2400, 90e9, 0.24);
  const Vec3 drift{-1.0, -0.8, -0.6};
  const Vec3 t = unit(cross(n, {0.2, 0.3, 1.0}));
  set_velocity(p, 0, drift + (-0.03) * n + 0.004 * t);
  set_velocity(p, 1, drift + 0.03 * n - 0.004 * t);
  set_spin(p, 0, {30, -50, 20});
  set_spin(p, 1, {-10, 20, 40});
  dem::Domain domain;
  for (int axis = 0; axis < 3; ++axis) {
    domain.periodic[axis] = periodic[axis];
    domain.lo[axis] = periodic[axis] ? kLo : -1.0;
    domain.hi[axis] = periodic[axis] ? kLo + kL : 1.0;
  }
  SceneOptions o;
  o.friction = 0.3, o.restitution = 0.7, o.timestep_s = 1e-8, o.skin_m = 1e-6;  // rebuild every ~30 steps
  auto sim = make_scene(std::move(p), {}, o, domain);
  sim.settings().sort_every_rebuilds = 1;
  RunLog log;
  auto id0 = [&] { return position(sim.particles(), sim.particles().id[0] == 0 ? 0 : 1); };
  for (int k = 0; k < steps; ++k) {
    const Vec3 before = id0();
    sim.step();
    log.steps.push_back(snapshot(sim, periodic));
    const Snapshot& now = log.steps.back();
    if (now.normal != 0.0) {
      ++log.touching;
      if (norm(id0() - before) > 0.5 * kL) ++log.wraps_in_contact;
      const double ft = norm(now.force[0] - (now.normal / norm(now.separation)) * now.separation);
      (std::fabs(ft - 0.3 * std::fabs(now.normal)) < 1e-9 * std::fabs(now.normal) ? log.sliding : log.sticking) += 1;
    }
  }
  log.rebuilds = sim.rebuild_count();
  return log;
}

bool same(const Vec3& a, const Vec3& b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

// The same pair twice: across the low faces of the periodic axes (pebble 0 just inside the
// corner, pebble 1 beyond the faces, wrapped by the engine) and shifted by kShift into the interior.
void expect_identical(const std::array<bool, 3>& periodic, Vec3 n, const char* what) {
  Vec3 boundary{0.0101, -0.0203, 0.0051};  // non-periodic axes: anywhere
  Vec3 interior = boundary;
  double* b[3] = {&boundary.x, &boundary.y, &boundary.z};
  double* in[3] = {&interior.x, &interior.y, &interior.z};
  for (int axis = 0; axis < 3; ++axis)
    if (periodic[axis]) *b[axis] = kLo + 2e-6, *in[axis] = *b[axis] + kShift;
  const int steps = 400;
  const RunLog across = run(boundary, n, periodic, steps);
  const RunLog inside = run(interior, n, periodic, steps);
  SCOPED_TRACE(what);
  ASSERT_EQ(across.steps.size(), inside.steps.size());
  int differing = 0;
  double worst = 0;
  for (std::size_t k = 0; k < across.steps.size(); ++k) {
    const Snapshot &x = across.steps[k], &y = inside.steps[k];
    bool equal = x.normal == y.normal && same(x.shear, y.shear) && same(x.separation, y.separation);
    for (int q = 0; q < 2; ++q)
      equal = equal && same(x.force[q], y.force[q]) && same(x.torque[q], y.torque[q]) &&
              same(x.velocity[q], y.velocity[q]) && same(x.spin[q], y.spin[q]);
    if (!equal) {
      ++differing;
      const double scale = std::max(norm(y.force[0]), 1e-300);
      worst = std::max(worst, norm(x.force[0] - y.force[0]) / scale);
    }
  }
  std::printf("[ measured ] %s: %d touching steps (%d sliding, %d sticking), %d wrap(s) in contact, %llu/%llu "
              "rebuilds, %d of %d steps differ (worst relative force difference %.1e)\n",
              what, across.touching, across.sliding, across.sticking, across.wraps_in_contact,
              static_cast<unsigned long long>(across.rebuilds),
              static_cast<unsigned long long>(inside.rebuilds), differing, steps, worst);
  EXPECT_EQ(differing, 0) << "worst relative force difference " << worst;
  // The scene really exercises what it claims.
  EXPECT_GT(across.touching, 150);
  EXPECT_GT(across.sliding, 10);
  EXPECT_GT(across.sticking, 10);
  EXPECT_GT(across.rebuilds, 5u);
  EXPECT_GE(across.wraps_in_contact, 1);  // history carried from a ghost pair to an owned one
  EXPECT_EQ(inside.wraps_in_contact, 0);
  EXPECT_EQ(across.touching, inside.touching);
}

}  // namespace

TEST(PeriodicContact, AcrossAFaceEqualsInteriorBitwise) {
  const ScopedThreads one_thread(1);
  expect_identical({true, false, false}, unit({0.8, 0.3, 0.52}), "face (x periodic)");
}

TEST(PeriodicContact, AcrossAnEdgeEqualsInteriorBitwise) {
  const ScopedThreads one_thread(1);
  expect_identical({true, true, false}, unit({0.6, 0.55, 0.58}), "edge (x, y periodic)");
}

TEST(PeriodicContact, AcrossACornerEqualsInteriorBitwise) {
  const ScopedThreads one_thread(1);
  expect_identical({true, true, true}, unit({0.55, 0.6, 0.58}), "corner (x, y, z periodic)");
}

}  // namespace validation_periodic_contact_test
}  // namespace
