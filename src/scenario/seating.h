#pragma once
// The strain origin of a compression: the bed height at seating. Lab oedometers count strain from
// a small seating stress because the first contact of a rough surface is ill-defined. The first
// crossing of that stress is not reliable either. A platen that meets the bed's loose top pebbles
// at speed can push the stress over the seating stress for a moment, by inertia, and then the
// stress falls back below it while the bed beneath takes up the load. Bed A.1 at the study's
// 40 mm/s does this: 5.2 kPa, then 3.6 kPa, against a 5 kPa seating stress. Counted from that
// moment, its strain at 6 MPa was 4 % larger than at 20 mm/s, though the two curves agree within
// 0.06 % of the peak stress against the travel from first contact (docs/validation.md).
//
// So seating is the last upward crossing of the seating stress before the stress reaches
// `confirm_factor` times it without falling back below it. A confirm factor of 1 gives the first
// crossing, the rule before session 33.
namespace pebbledem::scenario {

// What one step's platen stress does to the strain origin while it is not fixed yet.
struct SeatingStep {
  bool changes = false;     // a crossing upwards, a fall back below, or the origin fixed
  bool fixed = false;       // the origin is fixed now, at `candidate_m`
  double candidate_m = 0;   // the bed height at the crossing that may become the origin (0: none)
};

// `candidate_m` is the current candidate (0: none); `height_m` the bed height at this step.
inline SeatingStep seating_step(double stress_Pa, double height_m, double candidate_m, double seating_stress_Pa,
                                double confirm_factor) {
  SeatingStep s;
  if (!(stress_Pa >= seating_stress_Pa)) {
    s.changes = candidate_m > 0;  // back below: that crossing was a transient
    return s;
  }
  s.candidate_m = candidate_m > 0 ? candidate_m : height_m;
  s.fixed = stress_Pa >= confirm_factor * seating_stress_Pa;
  s.changes = candidate_m <= 0 || s.fixed;
  return s;
}

}  // namespace pebbledem::scenario
