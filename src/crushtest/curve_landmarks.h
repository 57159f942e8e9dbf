#pragma once
// Where a crush curve's phases are: the noise of the force signal, the start of the load, and the
// crush point (the peak force before the first abrupt drop, or the maximum when the record ends
// without one, as Zwick exports mostly do).
#include <cstddef>

#include "crushtest/crush_curve.h"

namespace pebbledem::crushtest {

struct LandmarkOptions {
  // A drop is a sample below this fraction of the running maximum (the issue: "well under half").
  double drop_fraction = 0.5;
  // Drops count only after the force has reached this fraction of the record's maximum.
  double significant_fraction = 0.1;
  // The crush force must exceed this many noise standard deviations, or the curve never rose
  // clear of the noise (the maximum of pure noise over thousands of samples is about 4 sd).
  double clear_of_noise_sd = 10.0;
  // The load starts after the last sample (before the crush) at or below this many noise sd
  // (or 0.5 % of the crush force, whichever is larger).
  double load_threshold_sd = 5.0;
  // Fewer samples than this between the start of the load and the crush cannot be fitted.
  std::size_t min_points = 10;
};

struct CurveLandmarks {
  double noise_N = 0.0;            // robust sd of the force noise, from the first samples
  double load_threshold_N = 0.0;   // force above which the pebble is taken as loaded
  std::size_t load_start = 0;      // first sample of the final rise (0: loaded from the start)
  std::size_t crush = 0;           // sample of the crush point
  bool drop_recorded = false;      // the record shows the drop after the crush
  bool loaded_from_start = false;  // no sample before the crush is at or below the threshold (pre-load)
};

// Throws InputError naming the file (and line) when the curve cannot be analysed: too few samples,
// a force that never rises clear of the noise, or too few samples before the crush.
CurveLandmarks find_landmarks(const CrushCurve& curve, const LandmarkOptions& options = {});

}  // namespace pebbledem::crushtest
