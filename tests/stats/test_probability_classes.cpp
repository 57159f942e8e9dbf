// Equal-probability classes of a Weibull law (the paper's ten pebble types of set B).
#include <gtest/gtest.h>

#include <cmath>

#include "stats/probability_classes.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace stats_probability_classes_test {

using namespace pebbledem::stats;

TEST(ProbabilityClasses, TenClassesOfTheLi4SiO4Law) {
  // Weibull(1.6, 54.7 GPa) of physics notes 1.3 (mean 49 GPa).
  const Weibull law{1.6, 54.7};
  const auto classes = equal_probability_classes(law, 10);
  ASSERT_EQ(classes.size(), 10u);
  double probability = 0.0, mean_of_representatives = 0.0;
  for (std::size_t i = 0; i < classes.size(); ++i) {
    const auto& c = classes[i];
    EXPECT_EQ(c.index, static_cast<int>(i));
    EXPECT_NEAR(c.probability, 0.1, 1e-15);
    EXPECT_LT(c.lower, c.representative);
    EXPECT_LT(c.representative, c.upper);
    if (i > 0) {
      EXPECT_DOUBLE_EQ(c.lower, classes[i - 1].upper);
    }
    probability += c.probability;
    mean_of_representatives += c.representative / 10.0;
  }
  EXPECT_NEAR(probability, 1.0, 1e-14);
  EXPECT_EQ(classes.front().lower, 0.0);
  EXPECT_TRUE(std::isinf(classes.back().upper));
  // Conditional means make the types reproduce the law's mean exactly (to rounding, 1e-10).
  EXPECT_NEAR(mean_of_representatives, law.mean(), 1e-10 * law.mean());
  EXPECT_NEAR(law.mean(), 49.0, 0.1);
  // The fifth class straddles the 45 % quantile (the notes' mid-decile value 39.6 GPa) within 1 GPa:
  // the conditional mean of a narrow central class is close to its mid quantile.
  EXPECT_NEAR(classes[4].representative, law.quantile(0.45), 1.0);
  EXPECT_NEAR(law.quantile(0.45), 39.6, 0.1);
  EXPECT_THROW(equal_probability_classes(law, 0), std::invalid_argument);
}

}  // namespace stats_probability_classes_test
}  // namespace
