#pragma once
// The whole analysis of one crush curve: landmarks, the kappa fit (least squares of Eq. 2 or the
// paper's scan), the free-exponent check, crush force and travel, strain energy, the bed critical
// force of Eq. 7, and the flags that mark a pebble as doubtful.
#include <optional>
#include <string>
#include <vector>

#include "crushtest/crush_curve.h"
#include "crushtest/curve_landmarks.h"
#include "crushtest/hertz_fit.h"
#include "crushtest/kappa_scan.h"
#include "crushtest/power_law_fit.h"
#include "physics/crush_criterion.h"
#include "physics/materials.h"

namespace pebbledem::crushtest {

enum class FitMethod { least_squares, scan };

struct AnalysisSettings {
  physics::Material material;                        // E_bulk and Poisson ratio of the pebbles
  physics::ElasticSolid anvil = physics::kHardenedSteelAnvil;
  FitMethod method = FitMethod::least_squares;
  LandmarkOptions landmarks;
  KappaScanSettings scan;
  // Flags (defaults and their reasons in docs/crush-analysis.md).
  double min_r2 = 0.98;               // poor_fit below
  double min_exponent = 1.0;          // non_hertzian_exponent outside [min_exponent, max_exponent]:
  double max_exponent = 2.5;          //   below 1 the curve is concave (progressive cracking)
  double max_seating_fraction = 0.55;  // long_seating above (Hertz: 0.40 or less; see seating_fraction)
  std::optional<double> force_limit_N;  // force_limit at or above (load-cell or machine stop; the crush force is censored)
  physics::LabEnergyPerContact energy_per_contact = physics::LabEnergyPerContact::total;
};

// Flag names, as written to pebbles.csv and summary.json.
inline constexpr const char* kFlagKappaAbove1 = "kappa_above_1";
inline constexpr const char* kFlagStifferThanAnvil = "stiffer_than_anvil";
inline constexpr const char* kFlagPoorFit = "poor_fit";
inline constexpr const char* kFlagNonHertzian = "non_hertzian_exponent";
inline constexpr const char* kFlagLongSeating = "long_seating";
inline constexpr const char* kFlagForceLimit = "force_limit";
inline constexpr const char* kFlagScanLimit = "kappa_at_scan_limit";

struct PebbleFit {
  std::string pebble;
  std::string source;
  double diameter_m = 0.0;
  std::size_t samples = 0;
  CurveLandmarks landmarks;
  HertzFit hertz;                  // the least-squares fit (always computed)
  std::optional<KappaScan> scan;   // with FitMethod::scan
  PowerLawFit power_law;
  // Results of the chosen method:
  double contact_offset_m = 0.0;
  double E_star_Pa = 0.0;          // pebble-anvil
  double E_pebble_Pa = 0.0;        // +inf when E* reaches the anvil's limit
  double kappa = 0.0;              // E_pebble / E_bulk, never clipped
  double r2 = 0.0;
  double crush_force_N = 0.0;
  double crush_travel_m = 0.0;     // from the contact to the crush
  double strain_energy_J = 0.0;    // from where the force starts (contact, or the start of a seating phase) to the crush
  double bed_critical_force_N = 0.0;  // Eq. 7 for a contact with an identical pebble (NaN if E is infinite)
  double seating_fraction = 0.0;   // travel below a quarter of the crush force / loaded travel (Hertz <= 0.40)
  std::vector<std::string> flags;
  MachineReport machine;

  bool flagged() const { return !flags.empty(); }
  std::string flag_text() const;   // flags joined by ';'
};

// Throws InputError (one line naming file, line and problem) when the curve cannot be analysed.
PebbleFit analyse_pebble(const CrushCurve& curve, const AnalysisSettings& settings);

}  // namespace pebbledem::crushtest
