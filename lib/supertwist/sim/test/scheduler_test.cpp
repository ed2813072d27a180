#include "supertwist/sim/scheduler.hpp"

#include <gtest/gtest.h>

namespace supertwist::sim {
namespace {

TEST(Scheduler, RatesAreExactOver60Seconds) {
  const Rates r;
  const std::int64_t n_ticks = 60LL * r.physics_hz;
  const RateDivider mocap(r.mocap_hz, r.physics_hz), ctrl(r.controller_hz, r.physics_hz),
      inner(r.inner_loop_hz, r.physics_hz);
  std::int64_t n_mocap = 0, n_ctrl = 0, n_inner = 0, last = -1, min_gap = 1000, max_gap = 0;
  for (std::int64_t n = 0; n < n_ticks; ++n) {
    if (mocap.fires(n)) {
      ++n_mocap;
      if (last >= 0) {
        min_gap = std::min(min_gap, n - last);
        max_gap = std::max(max_gap, n - last);
      }
      last = n;
    }
    n_ctrl += ctrl.fires(n);
    n_inner += inner.fires(n);
  }
  EXPECT_EQ(n_mocap, 7200);
  EXPECT_EQ(n_ctrl, 12000);
  EXPECT_EQ(n_inner, 60000);
  EXPECT_EQ(mocap.count(n_ticks), 7200);
  EXPECT_EQ(ctrl.count(n_ticks), 12000);
  EXPECT_EQ(min_gap, 8);  // 1000/120 = 8.33 ticks: gaps of 8 and 9, never drifting
  EXPECT_EQ(max_gap, 9);
}

TEST(Scheduler, RatesStayExactWithASmallerPhysicsStep) {
  const RateDivider mocap(120, 4000), ctrl(200, 4000);
  std::int64_t n_mocap = 0, n_ctrl = 0;
  for (std::int64_t n = 0; n < 60LL * 4000; ++n) {
    n_mocap += mocap.fires(n);
    n_ctrl += ctrl.fires(n);
  }
  EXPECT_EQ(n_mocap, 7200);
  EXPECT_EQ(n_ctrl, 12000);
  // controller ticks fall exactly every 20 physics ticks
  EXPECT_TRUE(ctrl.fires(0));
  EXPECT_TRUE(ctrl.fires(20));
  EXPECT_FALSE(ctrl.fires(19));
  EXPECT_FALSE(ctrl.fires(21));
}

// The divider answers from a running remainder when asked tick after tick; whatever the order of
// the questions (in sequence, repeated, jumping back and forth, rates above the base), each answer
// is the formula's: floor(n r / R) moved at n, or n = 0.
TEST(Scheduler, EveryOrderOfQuestionsGetsTheFormulasAnswer) {
  auto formula = [](std::int64_t n, std::int64_t r, std::int64_t b) {
    return n == 0 || (n * r) / b != ((n - 1) * r) / b;
  };
  const std::pair<int, int> rates[] = {{120, 1000}, {200, 1000}, {1000, 1000}, {7, 1000},
                                       {999, 1000}, {3, 4},      {2500, 1000}, {1, 1}};
  std::uint64_t lcg = 12345;
  for (const auto& [r, b] : rates) {
    const RateDivider d(r, b);
    std::int64_t n = 0;
    for (int k = 0; k < 20000; ++k) {
      lcg = lcg * 6364136223846793005ULL + 1442695040888963407ULL;
      const unsigned pick = static_cast<unsigned>(lcg >> 60);
      if (pick < 10) {
        ++n;  // mostly the next tick
      } else if (pick < 12) {
        // the same n again
      } else if (pick < 14) {
        n = std::max<std::int64_t>(0, n - static_cast<std::int64_t>((lcg >> 32) % 50));
      } else {
        n += static_cast<std::int64_t>((lcg >> 32) % 5000);
      }
      ASSERT_EQ(d.fires(n), formula(n, r, b)) << r << "/" << b << " Hz at tick " << n;
    }
  }
}

TEST(Scheduler, InvalidRatesThrow) {
  Rates r;
  r.controller_hz = 2000;  // faster than physics
  EXPECT_THROW(r.validate(), std::invalid_argument);
  Rates z;
  z.mocap_hz = 0;
  EXPECT_THROW(z.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace supertwist::sim
