// Progress lines on stderr (scenario/progress.h): a phase of known length prints its fraction and
// ETA; one that ends on a criterion (a packing's relaxation) prints neither as a number, where it
// printed the share of a step budget it seldom uses (a 1,000,000-pebble packing read "ETA 355024 s"
// an hour before its end).
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

#include "scenario/progress.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace scenario_progress_test {

namespace {

// What `print` writes to stderr.
template <class Print>
std::string stderr_of(Print&& print) {
  std::fflush(stderr);
  char path[] = "/tmp/pebbledem-progress-XXXXXX";
  const int file = mkstemp(path);
  const int saved = dup(2);
  dup2(file, 2);
  print();
  std::fflush(stderr);
  dup2(saved, 2);
  close(saved);
  close(file);
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  std::remove(path);
  return text.str();
}

}  // namespace

TEST(Progress, AKnownPhasePrintsItsFractionAndEta) {
  pebbledem::scenario::ProgressReporter progress("pack", false, 0.0);
  pebbledem::scenario::ProgressState s;
  s.fraction = 0.25, s.phase = "compacting", s.particle_steps = 1e6;
  const std::string line = stderr_of([&] { progress.update(s, true); });
  EXPECT_NE(line.find("[pack]  25.0% compacting"), std::string::npos) << line;
  EXPECT_NE(line.find(" ETA "), std::string::npos) << line;
  EXPECT_EQ(line.find("ETA open"), std::string::npos) << line;
}

TEST(Progress, APhaseThatEndsOnACriterionPrintsAnOpenEnd) {
  pebbledem::scenario::ProgressReporter progress("pack", false, 0.0);
  pebbledem::scenario::ProgressState s;
  s.fraction = 0.013, s.end_known = false, s.phase = "settling KE=1.42e-06 J (at rest below 1.00e-06 J)";
  const std::string line = stderr_of([&] { progress.update(s, true); });
  EXPECT_NE(line.find("[pack]     ? settling KE=1.42e-06 J (at rest below 1.00e-06 J)"), std::string::npos) << line;
  EXPECT_NE(line.find("ETA open"), std::string::npos) << line;
  EXPECT_EQ(line.find("1.3%"), std::string::npos) << "the budget's share was printed: " << line;
}

TEST(Progress, NothingDoneYetHasAnOpenEnd) {
  pebbledem::scenario::ProgressReporter progress("run", false, 0.0);
  pebbledem::scenario::ProgressState s;
  s.phase = "loading";
  const std::string line = stderr_of([&] { progress.update(s, true); });
  EXPECT_NE(line.find("[run]   0.0% loading"), std::string::npos) << line;
  EXPECT_NE(line.find("ETA open"), std::string::npos) << "printed ETA 0 s before the platen met the bed: " << line;
}

TEST(Progress, QuietPrintsNothing) {
  pebbledem::scenario::ProgressReporter progress("pack", true, 0.0);
  pebbledem::scenario::ProgressState s;
  EXPECT_EQ(stderr_of([&] { progress.update(s, true); }), "");
}

// A resumed task's counters include the sessions before it; the rate and the ETA count from its
// first update in this process (a resumed 1M-pebble run printed 2.8e8 particle-steps/s, ETA 150 s).
TEST(Progress, AResumedTaskCountsFromItsFirstUpdate) {
  pebbledem::scenario::ProgressReporter progress("run", false, 0.0);
  progress.resumed();
  pebbledem::scenario::ProgressState s;
  s.fraction = 0.3, s.phase = "loading", s.particle_steps = 4e10;
  const std::string first = stderr_of([&] { progress.update(s, true); });
  EXPECT_NE(first.find(" ? particle-steps/s"), std::string::npos) << first;
  EXPECT_NE(first.find("ETA open"), std::string::npos) << first;
  usleep(20000);
  s.fraction = 0.4, s.particle_steps = 4e10 + 1e3;  // 1,000 particle-steps in about 20 ms
  const std::string next = stderr_of([&] { progress.update(s, true); });
  const auto at = next.find(" particle-steps/s");
  ASSERT_NE(at, std::string::npos) << next;
  const double rate = std::stod(next.substr(next.rfind(' ', at - 1) + 1));
  EXPECT_GT(rate, 1e3) << next;   // 1,000 in at most 1 s
  EXPECT_LT(rate, 1e5) << next;   // 1,000 in at least 10 ms; counting from 0 gives 2e12
  const auto eta_at = next.find("ETA ");
  ASSERT_NE(eta_at, std::string::npos) << next;
  const double eta = std::stod(next.substr(eta_at + 4));
  EXPECT_LT(eta, 1.0) << "0.1 of the task in about 20 ms leaves 0.6 for about 0.12 s: " << next;
}

}  // namespace scenario_progress_test
}  // namespace
