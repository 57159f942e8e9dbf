#pragma once
// Progress of a long run on stderr: percent, simulated time, stress, strain, rate, ETA. At most one
// line every couple of seconds; silent when quiet.
#include <chrono>
#include <string>

namespace pebbledem::scenario {

struct ProgressState {
  double fraction = 0;          // 0..1 of the whole task
  double simulated_time_s = 0;
  double stress_Pa = 0;
  double strain = 0;
  double particle_steps = 0;    // since start
  std::string phase;
  // False for a phase that ends on a criterion (a packing's relaxation ends when the bed is at
  // rest): its end, and so the fraction and the ETA, are not known, and print as "?" and "open"
  // rather than as the share of a step budget the phase seldom uses.
  bool end_known = true;
};

class ProgressReporter {
 public:
  ProgressReporter(std::string label, bool quiet, double interval_s = 2.0);
  void update(const ProgressState& state, bool force = false);
  void finish(const std::string& message);
  // A warning on stderr, printed even when quiet (it is not progress).
  void warn(const std::string& message) const;
  bool quiet() const { return quiet_; }

 private:
  std::string label_;
  bool quiet_;
  double interval_s_;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace pebbledem::scenario
