#pragma once
// Walls: infinite planes, Hertz with R_wall -> infinity (R* = R_pebble, m* = m_pebble), their own
// E, nu and friction. A wall is fixed or driven along its normal; the driver (a loading programme)
// sets its velocity each step.
#include <string>
#include <vector>

#include "dem/particles.h"

namespace pebbledem::dem {

struct PlaneWall {
  std::string name;        // "bottom", "platen", "x_low", ...
  Vec3 normal;             // unit normal pointing into the bed
  double offset = 0;       // the plane is {x : normal . x = offset}
  double velocity = 0;     // along the normal [m/s] (negative moves it away from the bed)
  double E_Pa = 220e9;
  double poisson_ratio = 0.3;
  double friction = 0.2;
  bool active = true;

  double elastic_compliance() const { return (1.0 - poisson_ratio * poisson_ratio) / E_Pa; }
  double shear_compliance() const { return 2.0 * (2.0 - poisson_ratio) * (1.0 + poisson_ratio) / E_Pa; }
  // Signed distance of a point from the plane, positive on the bed's side.
  double distance(double px, double py, double pz) const {
    return normal.x * px + normal.y * py + normal.z * pz - offset;
  }
};

// What the bed exerts on each wall in the last step (sums over its contacts) [N]. The tangential
// load, which nothing steers on, is summed when asked for: Simulation::wall_shear_loads.
struct WallLoad {
  double normal = 0;  // along -normal (pushing the wall away from the bed), >= 0 in compression
  std::size_t contacts = 0;
};

}  // namespace pebbledem::dem
