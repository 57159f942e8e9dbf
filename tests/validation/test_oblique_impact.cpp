// Validation 3: oblique impacts with friction (Chung & Ooi 2011 test 4; physics-notes 8.1).
// R 2.5 mm, |v| 3.9 m/s, mu 0.092, e 0.98, aluminium alloy (70 GPa, 0.33, 2700 kg/m3) and alumina
// (380 GPa, 0.23, 4000 kg/m3) onto a rigid plane (1000x stiffer), incidence theta from the normal.
//
// Checks, each chosen so that a specific wrong implementation fails:
// - Gross sliding (tan theta >= 3.5 mu (1+e)): the rigid-body limits v_t - v_t' = mu (1+e) v_n and
//   w' R = 2.5 mu (1+e) v_n within 2 %, spin about n x t (a torque sign error flips it, a wrong
//   inertia or lever arm scales it).
// - All angles, including the small ones where the Mindlin no-slip spring matters: the rebound
//   contact-point velocity and spin within 0.003 |v_t| of a reference integration of the same
//   contact law reduced to one normal and one tangential coordinate (written here from the
//   formulas of physics-notes 7.2-7.3, integrated with a 20x finer step). A wrong k_t (0.09-0.9
//   |v_t| in the no-slip limit below), a wrong tangential inertia or lever arm (0.013 |v_t| at
//   5 deg for arms of the full radius) moves the small-angle rebound past it.
//   The Mindlin hallmarks (Maw, Barber & Fawcett 1976; Thornton et al. 2011; Chung & Ooi figs. of
//   test 4): at near-normal incidence the tangential elasticity returns most of the
//   tangential velocity; at intermediate angles the contact point rebounds backwards (v_t' < 0)
//   and the spin exceeds the rigid rolling value 5/7 v_t / R, which rigid-body theory forbids
//   (so a bound of the spin by the rolling value would be the wrong check for this model).
// - No-slip limit (mu large, e = 1): tangential restitution of the contact point against the
//   same reduced reference within 0.5 % of v_t (it depends only on k_t/k_n and the inertia).
// - Sphere-sphere: total angular momentum conserved to round-off (the tangential forces of both
//   pebbles act at one contact point), equal spins of two equal spheres, spins against the
//   rigid-body gross-sliding limit, and the tangential spring kept in the current tangent plane
//   as the normal rotates (a missing rotation leaves a normal component of 1e-4..1e-3 |F|).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "dem/pair_normal_force.h"
#include "dem_test_scenes.h"
#include "physics/hertz.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace validation_oblique_impact_test {

using namespace pebbledem;
using namespace pebbledem::scenes;  // vector helpers and operators
using dem::Vec3;

namespace {

struct Material {
  double E, nu, rho;
};
constexpr Material kAlAlloy{70e9, 0.33, 2700};
constexpr Material kAlumina{380e9, 0.23, 4000};
constexpr double kR = 2.5e-3, kSpeed = 3.9, kMu = 0.092, kE = 0.98;

// A generic orientation, so that a component mix-up in the vector algebra cannot hide.
const Vec3 kNormal = unit({0.3, -0.5, 0.8});
const Vec3 kTangent = unit(cross(kNormal, {1, 0, 0}));
const Vec3 kBinormal = cross(kNormal, kTangent);  // friction spins the pebble about +binormal

struct Rebound {
  double vn = 0;       // normal velocity after, away from the wall (or apart) [m/s]
  double vt = 0;       // centre tangential velocity after [m/s]
  double contact = 0;  // contact-point tangential velocity after [m/s]
  double spin = 0;     // spin about the binormal after [rad/s] (sphere 1 for pairs)
  double spin2 = 0;    // sphere 2's
};

// --- Reference: the same contact law on one normal and one tangential coordinate ---
// Bodies: a sphere (mass m, inertia I) against a wall (m2 = inf) or a second sphere. Normal
// overlap delta with approach rate; tangential relative centre velocity u; spins w1, w2 about the
// binormal; spring xi along t. Lever arm c = R - delta/2 (LIGGGHTS' cri). Velocity Verlet with
// forces from half-step velocities, as the engine does (and LIGGGHTS' nve/sphere), at a finer step.
struct ReducedBody {
  double m, I, R;
};
Rebound reduced_impact(const ReducedBody& b1, const ReducedBody* b2, double E_star, double G_star, double v_n,
                       double v_t, double mu, double restitution, double dt) {
  const double m_star = b2 ? b1.m * b2->m / (b1.m + b2->m) : b1.m;
  const double R_star = b2 ? b1.R * b2->R / (b1.R + b2->R) : b1.R;
  const double damping = physics::damping_factor(restitution);
  double delta = 0, rate = v_n;  // overlap and its rate of increase
  double u = v_t, w1 = 0, w2 = 0, xi = 0, Fn = 0, Ft = 0;
  auto kick = [&](double h) {
    rate -= h * Fn / m_star;
    // Relative tangential centre velocity u = v1 - v2: F_t on 1, -F_t on 2.
    u += h * Ft / m_star;
    const double c1 = b1.R - 0.5 * delta;
    w1 += h * (-c1 * Ft) / b1.I;  // torque about the binormal on 1: (-c n) x (F_t t) = -c F_t b
    if (b2) w2 += h * (-(b2->R - 0.5 * delta) * Ft) / b2->I;  // on 2: (c n) x (-F_t t): same
  };
  auto slip = [&] { return u - (b1.R - 0.5 * delta) * w1 - (b2 ? (b2->R - 0.5 * delta) * w2 : 0.0); };
  bool touched = false;
  for (int step = 0; step < 100'000'000; ++step) {
    kick(0.5 * dt);
    delta += dt * rate;
    if (delta <= 0 && touched) break;
    touched = true;
    // Forces at the new overlap from the half-step velocities (physics-notes 7.2-7.3).
    const double a = std::sqrt(R_star * delta);
    const double S_n = 2 * E_star * a, S_t = 8 * G_star * a;
    Fn = (2.0 / 3.0) * S_n * delta + damping * std::sqrt(S_n * m_star) * rate;
    const double s = slip();
    xi += s * dt;
    if (S_t * std::fabs(xi) > mu * std::fabs(Fn)) {
      xi = std::copysign(mu * std::fabs(Fn) / S_t, xi);
      Ft = -S_t * xi;
    } else {
      Ft = -S_t * xi - damping * std::sqrt(S_t * m_star) * s;
    }
    kick(0.5 * dt);
  }
  delta = 0;
  Rebound r;
  r.vn = -rate, r.vt = u, r.contact = slip(), r.spin = w1, r.spin2 = w2;
  return r;
}

// --- The engine: a sphere onto a wall through the origin with normal kNormal ---
Rebound engine_wall_impact(const Material& mat, double theta, double mu, double restitution, double dt) {
  dem::ParticleStore p;
  p.add((kR * (1 + 1e-12)) * kNormal, kR, mat.rho, mat.E, mat.nu);
  const double v_n = kSpeed * std::cos(theta), v_t = kSpeed * std::sin(theta);
  scenes::set_velocity(p, 0, v_t * kTangent - v_n * kNormal);
  std::vector<dem::PlaneWall> walls{{"wall", kNormal, 0.0, 0.0, 1000 * mat.E, mat.nu, mu, true}};
  scenes::SceneOptions o;
  o.friction = mu, o.restitution = restitution, o.timestep_s = dt, o.skin_m = 0.2 * kR;
  auto sim = scenes::make_scene(std::move(p), std::move(walls), o);
  bool touched = false;
  for (int step = 0; step < 1'000'000; ++step) {
    sim.step();
    const double gap = dot(scenes::position(sim.particles(), 0), kNormal) - kR;
    if (gap < 0) touched = true;
    if (touched && gap > 0) break;  // apart: the last step's forces were zero
  }
  const auto& s = sim.particles();
  const Vec3 v = scenes::velocity(s, 0), w = scenes::spin(s, 0);
  EXPECT_NEAR(dot(v, kBinormal), 0.0, 1e-12 * kSpeed);  // motion stays in the plane of incidence
  EXPECT_NEAR(dot(w, kNormal), 0.0, 1e-12 * kSpeed / kR);
  EXPECT_NEAR(dot(w, kTangent), 0.0, 1e-12 * kSpeed / kR);
  Rebound r;
  r.vn = dot(v, kNormal), r.vt = dot(v, kTangent), r.spin = dot(w, kBinormal);
  r.contact = r.vt - kR * r.spin;  // contact point velocity relative to the wall, along t
  return r;
}

Rebound reference_wall_impact(const Material& mat, double theta, double mu, double restitution, double dt) {
  const double m = mat.rho * 4.0 / 3.0 * std::numbers::pi * kR * kR * kR;
  const double Ew = 1000 * mat.E;
  const double E_star = physics::effective_modulus(mat.E, mat.nu, Ew, mat.nu);
  const double G_star = physics::effective_shear_modulus(mat.E, mat.nu, Ew, mat.nu);
  Rebound r = reduced_impact({m, 0.4 * m * kR * kR, kR}, nullptr, E_star, G_star, kSpeed * std::cos(theta),
                             kSpeed * std::sin(theta), mu, restitution, dt);
  r.contact = r.vt - kR * r.spin;  // as measured on the engine, after separation
  return r;
}

double degrees(double d) { return d * std::numbers::pi / 180.0; }

}  // namespace

TEST(ObliqueImpact, GrossSlidingMatchesRigidBodyLimits) {
  const ScopedThreads one_thread(1);
  // tan(theta) >= 3.5 mu (1 + e) = 0.638, i.e. theta >= 32.5 deg: sliding throughout.
  double worst_e = 0, worst_dv = 0, worst_w = 0;
  for (const Material& mat : {kAlAlloy, kAlumina}) {
    for (double deg : {35.0, 45.0, 60.0, 75.0, 85.0}) {
      const double theta = degrees(deg);
      ASSERT_GE(std::tan(theta), 3.5 * kMu * (1 + kE));
      const double v_n = kSpeed * std::cos(theta), v_t = kSpeed * std::sin(theta);
      const auto r = engine_wall_impact(mat, theta, kMu, kE, 1e-8);
      const double impulse = kMu * (1 + kE) * v_n;  // tangential velocity change, rigid body
      SCOPED_TRACE(testing::Message() << "E " << mat.E << ", theta " << deg << " deg");
      EXPECT_NEAR(r.vn / v_n, kE, 0.02 * kE);
      EXPECT_NEAR((v_t - r.vt) / impulse, 1.0, 0.02);
      EXPECT_NEAR(r.spin * kR / (2.5 * impulse), 1.0, 0.02);
      worst_e = std::max(worst_e, std::fabs(r.vn / v_n / kE - 1));
      worst_dv = std::max(worst_dv, std::fabs((v_t - r.vt) / impulse - 1));
      worst_w = std::max(worst_w, std::fabs(r.spin * kR / (2.5 * impulse) - 1));
    }
  }
  std::printf("[ measured ] gross sliding, worst relative error: e %.2e, dv_t %.2e, spin %.2e\n", worst_e, worst_dv,
              worst_w);
}

TEST(ObliqueImpact, AllAnglesFollowTheReducedMindlinReference) {
  const ScopedThreads one_thread(1);
  // Chung & Ooi test 4 over the whole range, engine (3D, generic orientation, dt 1e-8 s, about
  // 1000 steps a contact) against the reduced reference (dt 5e-10 s). Measured worst deviation
  // 2e-4 v_t; lever arms of the full radius instead of r - delta/2 already give 0.013 at 5 deg.
  double most_negative = 0, largest_spin = 0, worst = 0;
  for (double deg : {1.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 40.0, 60.0}) {
    const double theta = degrees(deg);
    const double v_t = kSpeed * std::sin(theta);
    const auto r = engine_wall_impact(kAlAlloy, theta, kMu, kE, 1e-8);
    const auto ref = reference_wall_impact(kAlAlloy, theta, kMu, kE, 5e-10);
    SCOPED_TRACE(testing::Message() << "theta " << deg << " deg: contact v_t'/v_t " << r.contact / v_t << " (ref "
                                    << ref.contact / v_t << "), w'R/v_t " << r.spin * kR / v_t << " (ref "
                                    << ref.spin * kR / v_t << ")");
    EXPECT_NEAR(r.contact / v_t, ref.contact / v_t, 0.003);
    EXPECT_NEAR(r.spin * kR / v_t, ref.spin * kR / v_t, 0.003);
    EXPECT_NEAR(r.vn, ref.vn, 1e-3 * kSpeed);
    worst = std::max({worst, std::fabs(r.contact - ref.contact) / v_t, std::fabs(r.spin - ref.spin) * kR / v_t});
    if (deg == 1.0) {
      EXPECT_GT(r.contact / v_t, 0.8);  // near-normal: elastic tangential rebound
    }
    most_negative = std::min(most_negative, r.contact / v_t);
    largest_spin = std::max(largest_spin, r.spin * kR / v_t);
  }
  EXPECT_LT(most_negative, -0.25);          // the contact point rebounds backwards at 15-25 deg
  EXPECT_GT(largest_spin, 5.0 / 7.0 + 0.2);  // and the spin exceeds rigid rolling
  std::printf("[ measured ] all angles vs reduced reference: worst |dev|/v_t %.2e; min contact v_t'/v_t %.3f, "
              "max w'R/v_t %.3f\n", worst, most_negative, largest_spin);
}

TEST(ObliqueImpact, NoSlipLimitMatchesReference) {
  const ScopedThreads one_thread(1);
  // mu = 10: the spring never slides; e = 1. The tangential restitution of the contact point then
  // depends only on k_t / k_n = 6 G*/E* and the tangential inertia factor 1 + m R^2 / I = 3.5:
  // 0.914 for the Al alloy (k_t = 8 E* a instead of 8 G* a gives 1.004, k_t = (2/3) 8 G* a gives 0.007).
  for (const Material& mat : {kAlAlloy, kAlumina}) {
    const double theta = degrees(10.0), v_t = kSpeed * std::sin(theta);
    const auto r = engine_wall_impact(mat, theta, 10.0, 1.0, 1e-8);
    const auto ref = reference_wall_impact(mat, theta, 10.0, 1.0, 5e-10);
    SCOPED_TRACE(testing::Message() << "E " << mat.E << ": " << r.contact / v_t << " vs " << ref.contact / v_t);
    EXPECT_NEAR(r.contact / v_t, ref.contact / v_t, 0.005);
    std::printf("[ measured ] no-slip E %.0f GPa: contact v_t'/v_t %.4f, reference %.4f\n", mat.E / 1e9, r.contact / v_t,
                ref.contact / v_t);
    EXPECT_NEAR(r.vn / (kSpeed * std::cos(theta)), 1.0, 1e-3);  // elastic
  }
}

namespace {

struct PairImpact {
  Rebound rebound;
  double angular_momentum_drift = 0;  // |L_after - L_before| / |L_before|
  double max_tangent_normal_component = 0;  // max over steps of |xi.n|/|xi|
  int touching_steps = 0;
};

// Sphere 1 moves at kSpeed towards sphere 2 (at rest) with incidence theta to the line of centres.
PairImpact engine_pair_impact(const Material& mat, double theta, double mu, double restitution, double dt) {
  dem::ParticleStore p;
  const Vec3 c2{0.01, -0.02, 0.005};
  p.add(c2 + (2 * kR * (1 + 1e-12)) * kNormal, kR, mat.rho, mat.E, mat.nu);
  p.add(c2, kR, mat.rho, mat.E, mat.nu);
  const double v_n = kSpeed * std::cos(theta), v_t = kSpeed * std::sin(theta);
  scenes::set_velocity(p, 0, v_t * kTangent - v_n * kNormal);
  scenes::SceneOptions o;
  o.friction = mu, o.restitution = restitution, o.timestep_s = dt, o.skin_m = 0.2 * kR;
  auto sim = scenes::make_scene(std::move(p), {}, o);
  const Vec3 origin{0.003, 0.004, -0.002};  // any fixed point: the total momentum is conserved too
  const Vec3 L0 = scenes::angular_momentum(sim.particles(), origin);
  PairImpact out;
  bool touched = false;
  for (int step = 0; step < 1'000'000; ++step) {
    sim.step();
    const auto& s = sim.particles();
    const auto& pc = sim.pair_contacts();
    if (pc.size() != 1u) {
      ADD_FAILURE() << "expected one candidate pair, got " << pc.size();
      break;
    }
    if (dem::pair_touching(pc, 0)) {
      touched = true;
      ++out.touching_steps;
      const std::size_t i = pc.first[0], j = pc.second[0];
      const Vec3 n = unit(scenes::position(s, i) - scenes::position(s, j));
      const Vec3 xi{pc.shear_x[0], pc.shear_y[0], pc.shear_z[0]};
      const double xi_n = std::fabs(dot(xi, n)) / std::max(scenes::norm(xi), 1e-300);
      // (F_t's own normal part is tested on the contact law itself, tests/physics/test_hertz_mindlin.cpp:
      // the engine keeps no normal force to tell it from F . n.)
      out.max_tangent_normal_component = std::max(out.max_tangent_normal_component, xi_n);
    } else if (touched) {
      break;
    }
  }
  const auto& s = sim.particles();
  const Vec3 L1 = scenes::angular_momentum(s, origin);
  out.angular_momentum_drift = scenes::norm(L1 - L0) / scenes::norm(L0);
  // Sphere ids: the spatial sort may reorder the store.
  const std::size_t a = s.id[0] == 0 ? 0 : 1, b = 1 - a;
  const Vec3 dv = scenes::velocity(s, a) - scenes::velocity(s, b);
  out.rebound.vn = dot(dv, kNormal), out.rebound.vt = dot(dv, kTangent);
  out.rebound.spin = dot(scenes::spin(s, a), kBinormal), out.rebound.spin2 = dot(scenes::spin(s, b), kBinormal);
  EXPECT_NEAR(scenes::norm(scenes::spin(s, a) - scenes::spin(s, b)), 0.0, 1e-12 * std::fabs(out.rebound.spin))
      << "equal spheres get equal spins (same sense)";
  return out;
}

}  // namespace

TEST(ObliqueImpact, SphereSphereConservesAngularMomentumAndSpinsEqually) {
  const ScopedThreads one_thread(1);
  for (double deg : {10.0, 45.0, 60.0}) {
    const double theta = degrees(deg);
    const double v_n = kSpeed * std::cos(theta), v_t = kSpeed * std::sin(theta);
    const auto r = engine_pair_impact(kAlAlloy, theta, kMu, kE, 1e-8);
    SCOPED_TRACE(testing::Message() << "theta " << deg << " deg, drift " << r.angular_momentum_drift
                                    << ", tangent-plane error " << r.max_tangent_normal_component);
    EXPECT_GT(r.touching_steps, 500);
    EXPECT_LT(r.angular_momentum_drift, 1e-12);
    EXPECT_LT(r.max_tangent_normal_component, 1e-12);
    EXPECT_GT(r.rebound.spin, 0.0);  // friction opposes the slip: spin about +binormal
    std::printf("[ measured ] sphere-sphere %.0f deg: angular momentum drift %.1e, tangent-plane error %.1e\n", deg,
                r.angular_momentum_drift, r.max_tangent_normal_component);
    if (std::tan(theta) >= 3.5 * kMu * (1 + kE)) {
      // Rigid-body gross sliding, each sphere: w' = R mu (1+e) m* v_n / I = 1.25 mu (1+e) v_n / R.
      // (The line of centres turns by v_t t_c / 2R ~ 7e-3 rad during the contact, which the
      // instantaneous rigid-body impact ignores: -0.5 % at 45 deg, -1.5 % at 70 deg.)
      EXPECT_NEAR(r.rebound.spin * kR / (1.25 * kMu * (1 + kE) * v_n), 1.0, 0.02);
      std::printf("[ measured ]   spin / rigid-body limit %.4f\n", r.rebound.spin * kR / (1.25 * kMu * (1 + kE) * v_n));
    } else {
      // Stick-slip: against the reduced reference for two spheres (fixed normal; the real normal
      // turns by ~1e-3 rad during the contact, hence 0.02 v_t).
      const double m = kAlAlloy.rho * 4.0 / 3.0 * std::numbers::pi * kR * kR * kR;
      const ReducedBody body{m, 0.4 * m * kR * kR, kR};
      const double E_star = physics::effective_modulus(kAlAlloy.E, kAlAlloy.nu, kAlAlloy.E, kAlAlloy.nu);
      const double G_star = physics::effective_shear_modulus(kAlAlloy.E, kAlAlloy.nu, kAlAlloy.E, kAlAlloy.nu);
      const auto ref = reduced_impact(body, &body, E_star, G_star, v_n, v_t, kMu, kE, 5e-10);
      EXPECT_NEAR(r.rebound.spin * kR / v_t, ref.spin * kR / v_t, 0.02);
      EXPECT_NEAR(r.rebound.vt / v_t, ref.vt / v_t, 0.02);
      std::printf("[ measured ]   spin w'R/v_t %.4f (reference %.4f), v_t'/v_t %.4f (reference %.4f)\n",
                  r.rebound.spin * kR / v_t, ref.spin * kR / v_t, r.rebound.vt / v_t, ref.vt / v_t);
    }
  }
}

}  // namespace validation_oblique_impact_test
}  // namespace
