#pragma once
// The lab strain energy to crush, W = integral of F ds from the contact to the crush point, by the
// trapezoid rule over the measured samples (the quantity of the paper's Eq. 4-7).
#include <cstddef>

#include "crushtest/crush_curve.h"

namespace pebbledem::crushtest {

// From the contact offset s0 to sample `crush`. When s0 falls inside the record, the integral
// starts at (s0, 0) and run-in samples before it are ignored; when it lies before the first sample
// (a pre-loaded record) it starts at the first sample, as the Zwick's own "Strain energy" does,
// since the force below the pre-load was never measured (see hertz_energy_below). Backward jitter of the travel is
// integrated as recorded, so it cancels.
double strain_energy_to_crush(const CrushCurve& curve, double contact_offset_m, std::size_t crush);

// The energy a Hertz contact of prefactor A (F = A u^(3/2)) stores up to the force F0:
// (2/5) F0 (F0/A)^(2/3). Added for a record that starts in contact, for the part below its
// pre-load that was never measured. It depends on the fitted stiffness only, not on the fitted
// contact offset, which on far-from-Hertz curves can lie implausibly far before the record.
double hertz_energy_below(double force_N, double prefactor);

}  // namespace pebbledem::crushtest
