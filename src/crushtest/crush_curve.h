#pragma once
// One single-pebble crush test as read from a file, in SI units: the pebble between two flat
// anvils, the force against the travel of the moving anvil.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace pebbledem::crushtest {

// What a Zwick testXpert header reports about its own analysis, kept to cross-check ours.
struct MachineReport {
  std::optional<double> max_force_N;
  std::optional<double> strain_energy_J;      // integral of F ds from travel 0 to the maximum force
  std::optional<double> travel_at_max_force_m;
  std::optional<double> preload_N;
};

struct CrushCurve {
  std::string pebble;               // id: the pebble column, or the file name without extension
  std::string source;               // the file, as named in messages
  double diameter_m = 0.0;
  std::vector<double> travel_m;     // in recording order (real travel can jitter backwards a little)
  std::vector<double> force_N;
  std::vector<std::size_t> line;    // 1-based line of each sample in the file, for messages
  MachineReport machine;

  std::size_t size() const { return force_N.size(); }
  // "file:line" of sample i (or just the file when lines are unknown).
  std::string where(std::size_t i) const {
    return i < line.size() ? source + ":" + std::to_string(line[i]) : source;
  }
};

// A pebble found in the input: its curve, or why it cannot be used (a one-line message that names
// the file and line). Batches skip unusable pebbles instead of stopping.
struct LoadedCurve {
  std::string pebble;
  std::string source;
  std::optional<CrushCurve> curve;
  std::string problem;
};

}  // namespace pebbledem::crushtest
