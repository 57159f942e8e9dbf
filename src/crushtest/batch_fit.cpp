#include "crushtest/batch_fit.h"

#include <optional>

#include "common/error.h"

namespace pebbledem::crushtest {

BatchFit fit_batch(const std::vector<LoadedCurve>& pebbles, const AnalysisSettings& settings) {
  const auto count = static_cast<std::ptrdiff_t>(pebbles.size());
  std::vector<std::optional<PebbleFit>> results(pebbles.size());
  std::vector<std::string> problems(pebbles.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (std::ptrdiff_t i = 0; i < count; ++i) {
    const LoadedCurve& loaded = pebbles[static_cast<std::size_t>(i)];
    if (!loaded.curve) {
      problems[static_cast<std::size_t>(i)] = loaded.problem;
      continue;
    }
    try {
      results[static_cast<std::size_t>(i)] = analyse_pebble(*loaded.curve, settings);
    } catch (const InputError& e) {
      problems[static_cast<std::size_t>(i)] = e.what();
    } catch (const std::exception& e) {
      problems[static_cast<std::size_t>(i)] = loaded.source + ": pebble '" + loaded.pebble + "': cannot be fitted: " + e.what();
    }
  }
  BatchFit batch;
  batch.read = pebbles.size();
  for (std::size_t i = 0; i < pebbles.size(); ++i) {
    if (results[i]) {
      batch.fitted.push_back(std::move(*results[i]));
      batch.input_index.push_back(i);
    } else {
      batch.skipped.push_back({pebbles[i].pebble, pebbles[i].source, problems[i]});
    }
  }
  return batch;
}

}  // namespace pebbledem::crushtest
