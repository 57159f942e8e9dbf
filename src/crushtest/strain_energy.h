#pragma once
// The lab strain energy to crush, W = integral of F ds from the contact to the crush point, by the
// trapezoid rule over the measured samples (the quantity of the paper's Eq. 4-7).
#include <cstddef>

#include "crushtest/crush_curve.h"

namespace pebbledem::crushtest {

// From the contact offset s0 to sample `crush`. When s0 falls inside the record, the integral
// starts at (s0, 0) and run-in samples before it are ignored; when it lies before the first sample
// (a pre-loaded record) it starts at the first sample, as the Zwick's own "Strain energy" does,
// since the force below the pre-load was never measured. Backward jitter of the travel is
// integrated as recorded, so it cancels.
double strain_energy_to_crush(const CrushCurve& curve, double contact_offset_m, std::size_t crush);

}  // namespace pebbledem::crushtest
