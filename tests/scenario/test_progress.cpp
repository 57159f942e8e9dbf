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
