#pragma once
// A batch of crush tests: each pebble analysed on its own (in parallel; the results do not depend
// on the thread count), the unusable ones set aside with the reason.
#include <string>
#include <vector>

#include "crushtest/curve_reader.h"
#include "crushtest/pebble_analysis.h"

namespace pebbledem::crushtest {

struct SkippedPebble {
  std::string pebble;
  std::string source;
  std::string reason;  // one line naming file, line and problem
};

struct BatchFit {
  std::vector<PebbleFit> fitted;     // in input order
  std::vector<std::size_t> input_index;  // of each fitted pebble in the input list
  std::vector<SkippedPebble> skipped;
  std::size_t read = 0;              // pebbles found in the input
};

BatchFit fit_batch(const std::vector<LoadedCurve>& pebbles, const AnalysisSettings& settings);

}  // namespace pebbledem::crushtest
