#include "supertwist/sim/random.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace supertwist::sim {
namespace {

TEST(Random, UniformFollowsTheStandardMt19937_64Sequence) {
  // [rand.predef]: the 10000th output of a default-constructed mt19937_64 is 9981545732273789042.
  Random r(5489u);
  Scalar u = 0.0;
  for (int i = 0; i < 10000; ++i) u = r.uniform();
  EXPECT_EQ(u, static_cast<Scalar>(9981545732273789042ull >> 11) * 0x1.0p-53);
}

// Our engine is std::mt19937_64, word for word, across several state updates and seeds.
TEST(Random, EngineGivesStdMt19937_64sWords) {
  for (const std::uint64_t seed : {0ULL, 1ULL, 5489ULL, 42ULL, 0xFFFFFFFFFFFFFFFFULL}) {
    Mt19937_64 ours(seed);
    std::mt19937_64 theirs(seed);
    for (int i = 0; i < 5000; ++i) ASSERT_EQ(ours(), theirs()) << "seed " << seed << " word " << i;
    ours.seed(seed + 1);
    theirs.seed(seed + 1);
    for (int i = 0; i < 700; ++i) ASSERT_EQ(ours(), theirs()) << "reseeded " << seed + 1;
  }
}

TEST(Random, SameSeedSameNormalsDifferentSeedDifferent) {
  Random a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 1000; ++i) {
    const Scalar x = a.normal(), y = b.normal(), z = c.normal();
    ASSERT_EQ(x, y);
    differs = differs || (x != z);
  }
  EXPECT_TRUE(differs);
  a.seed(42);
  Random d(42);
  EXPECT_EQ(a.normal(), d.normal());  // reseeding also drops the cached second value
}

TEST(Random, NormalHasZeroMeanUnitVariance) {
  Random r(7);
  const int n = 200000;
  Scalar s = 0.0, s2 = 0.0, s4 = 0.0;
  for (int i = 0; i < n; ++i) {
    const Scalar x = r.normal();
    s += x;
    s2 += x * x;
    s4 += x * x * x * x;
  }
  const Scalar mean = s / n, var = s2 / n - mean * mean;
  EXPECT_NEAR(mean, 0.0, 0.01);  // 4.5 standard errors
  EXPECT_NEAR(var, 1.0, 0.015);
  EXPECT_NEAR(s4 / n, 3.0, 0.1);  // Gaussian kurtosis
  EXPECT_EQ(r.normal(0.0), 0.0);
}

}  // namespace
}  // namespace supertwist::sim
