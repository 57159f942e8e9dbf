#include "dem/particles.h"

#include <algorithm>
#include <cassert>
#include <initializer_list>
#include <numbers>
#include <stdexcept>
#include <string>

namespace pebbledem::dem {

std::size_t ParticleStore::add(const Vec3& p, double radius_m, double density_kg_m3, double E_Pa, double nu,
                               double crush_energy_J) {
  assert(extended_size() == size() && "add pebbles before ghosts are created");
  const std::size_t i = size();
  x.push_back(p.x), y.push_back(p.y), z.push_back(p.z);
  vx.push_back(0), vy.push_back(0), vz.push_back(0);
  wx.push_back(0), wy.push_back(0), wz.push_back(0);
  radius.push_back(radius_m);
  elastic_compliance.push_back(0), shear_compliance.push_back(0), mass.push_back(0);
  owner.push_back(static_cast<std::uint32_t>(i));
  id.push_back(static_cast<std::uint32_t>(i));
  fx.push_back(0), fy.push_back(0), fz.push_back(0);
  tx.push_back(0), ty.push_back(0), tz.push_back(0);
  density.push_back(density_kg_m3);
  youngs_modulus.push_back(E_Pa);
  poisson_ratio.push_back(nu);
  crush_energy.push_back(crush_energy_J);
  refresh_derived(i);
  return i;
}

void ParticleStore::refresh_derived(std::size_t i) {
  const double r = radius[i];
  const double m = density[i] * (4.0 / 3.0) * std::numbers::pi * r * r * r;
  const double E = youngs_modulus[i], nu = poisson_ratio[i];
  mass[i] = m;
  elastic_compliance[i] = (1.0 - nu * nu) / E;
  shear_compliance[i] = 2.0 * (2.0 - nu) * (1.0 + nu) / E;
}

void ParticleStore::clear_ghosts() {
  const std::size_t n = size();
  for (auto* v : {&x, &y, &z, &vx, &vy, &vz, &wx, &wy, &wz, &radius, &elastic_compliance, &shear_compliance, &mass})
    v->resize(n);
  owner.resize(n);
  ghost_id.clear();
}

namespace {
using DoubleArray = std::vector<double> ParticleStore::*;
// The arrays that change from step to step, owned part of the extended ones first.
constexpr DoubleArray kExtendedMotion[] = {&ParticleStore::x,  &ParticleStore::y,  &ParticleStore::z,
                                           &ParticleStore::vx, &ParticleStore::vy, &ParticleStore::vz,
                                           &ParticleStore::wx, &ParticleStore::wy, &ParticleStore::wz};
constexpr DoubleArray kOwnedMotion[] = {&ParticleStore::fx, &ParticleStore::fy, &ParticleStore::fz,
                                        &ParticleStore::tx, &ParticleStore::ty, &ParticleStore::tz};
// The constants of a pebble (besides `owner`): of the extended arrays, then of the owned ones.
constexpr DoubleArray kExtendedConstants[] = {&ParticleStore::radius, &ParticleStore::elastic_compliance,
                                              &ParticleStore::shear_compliance, &ParticleStore::mass};
constexpr DoubleArray kOwnedConstants[] = {&ParticleStore::density,      &ParticleStore::youngs_modulus,
                                           &ParticleStore::poisson_ratio, &ParticleStore::crush_energy};
}  // namespace

void ParticleStore::assign_owned(const ParticleStore& from, OwnedArrays arrays) {
  const auto n = static_cast<std::ptrdiff_t>(from.size());
  for (auto member : kExtendedMotion) (this->*member).assign((from.*member).begin(), (from.*member).begin() + n);
  for (auto member : kOwnedMotion) this->*member = from.*member;
  ghost_id.clear();
  id = from.id;
  if (arrays == OwnedArrays::motion) {
    for (auto member : kExtendedConstants) std::vector<double>().swap(this->*member);
    for (auto member : kOwnedConstants) std::vector<double>().swap(this->*member);
    std::vector<std::uint32_t>().swap(owner);
    return;
  }
  for (auto member : kExtendedConstants) (this->*member).assign((from.*member).begin(), (from.*member).begin() + n);
  for (auto member : kOwnedConstants) this->*member = from.*member;
  owner.assign(from.owner.begin(), from.owner.begin() + n);  // an owned pebble is its own owner
}

bool ParticleStore::has_constants() const {
  const std::size_t n = size();
  return mass.size() == x.size() && crush_energy.size() == n && owner.size() == x.size();
}

void ParticleStore::complete_constants(const ParticleStore& from) {
  std::uint32_t id_bound = 0;
  for (std::uint32_t i : from.id) id_bound = std::max(id_bound, i + 1);
  constexpr std::uint32_t kAbsent = 0xFFFFFFFFu;
  std::vector<std::uint32_t> entry_of(id_bound, kAbsent);
  for (std::size_t e = 0; e < from.size(); ++e) entry_of[from.id[e]] = static_cast<std::uint32_t>(e);
  const std::size_t n = size();
  for (std::size_t k = 0; k < n; ++k)
    if (id[k] >= id_bound || entry_of[id[k]] == kAbsent)
      throw std::invalid_argument("ParticleStore::complete_constants: pebble " + std::to_string(id[k]) + " is not in the later state");
  const auto fill = [&](DoubleArray member) {
    std::vector<double>& into = this->*member;
    const std::vector<double>& source = from.*member;
    into.resize(n);
    for (std::size_t k = 0; k < n; ++k) into[k] = source[entry_of[id[k]]];
  };
  for (auto member : kExtendedConstants) fill(member);
  for (auto member : kOwnedConstants) fill(member);
  owner.resize(n);
  for (std::size_t k = 0; k < n; ++k) owner[k] = static_cast<std::uint32_t>(k);
}

void ParticleStore::add_ghost(std::size_t of, const Vec3& shift) {
  // Grow the extended arrays by an eighth at a time, not by doubling: ghosts are a few percent to a
  // few tens of percent of the pebbles, and a doubled capacity would hold ~100 B a pebble unused.
  if (x.size() == x.capacity()) {
    const std::size_t want = x.size() + std::max<std::size_t>(64, x.size() / 8);
    for (auto* v : {&x, &y, &z, &vx, &vy, &vz, &wx, &wy, &wz, &radius, &elastic_compliance, &shear_compliance, &mass})
      v->reserve(want);
    owner.reserve(want);
    ghost_id.reserve(want - size());
  }
  x.push_back(x[of] + shift.x), y.push_back(y[of] + shift.y), z.push_back(z[of] + shift.z);
  vx.push_back(vx[of]), vy.push_back(vy[of]), vz.push_back(vz[of]);
  wx.push_back(wx[of]), wy.push_back(wy[of]), wz.push_back(wz[of]);
  radius.push_back(radius[of]);
  elastic_compliance.push_back(elastic_compliance[of]);
  shear_compliance.push_back(shear_compliance[of]);
  mass.push_back(mass[of]);
  owner.push_back(owner[of]);
  ghost_id.push_back(pebble_id(of));
}

void ParticleStore::add_halo(std::uint32_t pebble, const Vec3& p, const Vec3& v, const Vec3& w, double radius_m,
                             double elastic_compliance_1_Pa, double shear_compliance_1_Pa, double mass_kg) {
  owner.push_back(static_cast<std::uint32_t>(x.size()));
  x.push_back(p.x), y.push_back(p.y), z.push_back(p.z);
  vx.push_back(v.x), vy.push_back(v.y), vz.push_back(v.z);
  wx.push_back(w.x), wy.push_back(w.y), wz.push_back(w.z);
  radius.push_back(radius_m);
  elastic_compliance.push_back(elastic_compliance_1_Pa);
  shear_compliance.push_back(shear_compliance_1_Pa);
  mass.push_back(mass_kg);
  ghost_id.push_back(pebble);
}

void ParticleStore::derive_ghost_ids() {
  const std::size_t n = size();
  ghost_id.resize(extended_size() - n);
  for (std::size_t e = n; e < extended_size(); ++e) ghost_id[e - n] = owner[e] < n ? id[owner[e]] : ghost_id[e - n];
}

namespace {
template <typename T>
void apply_order(std::vector<T>& v, const std::vector<std::uint32_t>& order, std::vector<T>& scratch) {
  scratch.resize(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) scratch[k] = v[order[k]];
  v.swap(scratch);
}
}  // namespace

void permute_values(std::vector<double>& values, const std::vector<std::uint32_t>& order) {
  std::vector<double> scratch;
  apply_order(values, order, scratch);
}

void ParticleStore::permute(const std::vector<std::uint32_t>& order) {
  assert(extended_size() == size());
  std::vector<double> scratch;
  for (auto* v : {&x, &y, &z, &vx, &vy, &vz, &wx, &wy, &wz, &radius, &elastic_compliance, &shear_compliance, &mass,
                  &fx, &fy, &fz, &tx, &ty, &tz, &density, &youngs_modulus, &poisson_ratio, &crush_energy})
    apply_order(*v, order, scratch);
  std::vector<std::uint32_t> scratch_u;
  apply_order(id, order, scratch_u);
  // `order` may keep a subset (removal, migration to another rank): owner follows the new size.
  owner.resize(order.size());
  for (std::size_t k = 0; k < owner.size(); ++k) owner[k] = static_cast<std::uint32_t>(k);
}

void ParticleStore::reserve(std::size_t n) {
  for (auto* v : {&x, &y, &z, &vx, &vy, &vz, &wx, &wy, &wz, &radius, &elastic_compliance, &shear_compliance, &mass,
                  &fx, &fy, &fz, &tx, &ty, &tz, &density, &youngs_modulus, &poisson_ratio, &crush_energy})
    v->reserve(n);
  owner.reserve(n);
  id.reserve(n);
}

}  // namespace pebbledem::dem
