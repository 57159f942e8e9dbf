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
  // A resumed task: its counters (particle_steps, fraction) include the sessions before this
  // process. The rate and the ETA count from the first update after this call, which prints
  // both as open; without it a resumed 1M-pebble run printed 2.8e8 particle-steps/s and "ETA 150 s".
  void resumed() { resumed_ = true; }
  void finish(const std::string& message);
  // A warning on stderr, printed even when quiet (it is not progress).
  void warn(const std::string& message) const;
  // Warnings held back as well: for a replay of steps already taken, whose warnings the run that
  // took them has printed once (cli/checkpointed_run.cpp).
  void mute_warnings() { warnings_ = false; }
  bool quiet() const { return quiet_; }

 private:
  std::string label_;
  bool quiet_;
  double interval_s_;
  bool resumed_ = false;
  bool warnings_ = true;
  // What the rate and the ETA count from: the start, or a resumed task's first update.
  double base_steps_ = 0, base_fraction_ = 0;
  std::chrono::steady_clock::time_point start_, last_, base_time_;
};

}  // namespace pebbledem::scenario
