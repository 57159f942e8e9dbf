#include "scenario/progress.h"

#include <cstdio>

#include <fmt/format.h>

namespace pebbledem::scenario {

ProgressReporter::ProgressReporter(std::string label, bool quiet, double interval_s)
    : label_(std::move(label)), quiet_(quiet), interval_s_(interval_s), start_(std::chrono::steady_clock::now()), last_(start_), base_time_(start_) {}

void ProgressReporter::update(const ProgressState& s, bool force) {
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  if (!force && std::chrono::duration<double>(now - last_).count() < interval_s_) return;
  last_ = now;
  if (resumed_) {
    resumed_ = false;
    base_steps_ = s.particle_steps, base_fraction_ = s.fraction, base_time_ = now;
  }
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double counted = std::chrono::duration<double>(now - base_time_).count();
  const double done_here = s.fraction - base_fraction_;
  const std::string rate = counted > 0 ? fmt::format("{:.3g}", (s.particle_steps - base_steps_) / counted) : std::string("?");
  const std::string done = s.end_known ? fmt::format("{:5.1f}%", 100.0 * s.fraction) : std::string("    ?");
  // Nothing done yet (a platen seating before the first contact, or a task just resumed) says
  // nothing of the rate either.
  const std::string left = s.end_known && done_here > 1e-6
                               ? fmt::format("ETA {:.0f} s", counted * (1.0 - s.fraction) / done_here)
                               : std::string("ETA open");
  std::fprintf(stderr, "%s\n",
               fmt::format("[{}] {} {} t={:.4g} s stress={:.4g} MPa strain={:.3f}% {} particle-steps/s "
                           "elapsed {:.0f} s {}",
                           label_, done, s.phase, s.simulated_time_s, s.stress_Pa / 1e6, 100.0 * s.strain, rate, elapsed,
                           left)
                   .c_str());
}

void ProgressReporter::warn(const std::string& message) const {
  if (!warnings_) return;
  std::fprintf(stderr, "%s\n", fmt::format("[{}] {}", label_, message).c_str());
}

void ProgressReporter::finish(const std::string& message) {
  if (quiet_) return;
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::fprintf(stderr, "%s\n", fmt::format("[{}] done in {:.1f} s: {}", label_, elapsed, message).c_str());
}

}  // namespace pebbledem::scenario
