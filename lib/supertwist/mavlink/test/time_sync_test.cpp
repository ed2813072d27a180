#include "supertwist/mavlink/time_sync.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <random>
#include <stdexcept>

#include "alloc_counter.hpp"

namespace supertwist::mavlink {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kS = 1'000'000'000;

/// Two ends of a link with one-way delays (ns) and a drop rate; the peer's clock is
/// remote = (ours - start) * (1 + drift) + boot. Each end answers the other's requests.
struct Link {
  std::int64_t d_out = 0;  ///< peer -> us
  std::int64_t d_in = 0;   ///< us -> peer
  std::int64_t jitter = 0;
  double drop = 0.0;
  double drift = 0.0;
  std::int64_t start = 5000 * kS;  ///< our time when the peer booted
  std::mt19937_64 rng{7};

  [[nodiscard]] std::int64_t remote(std::int64_t ours) const {
    return static_cast<std::int64_t>(std::llround(static_cast<double>(ours - start) * (1 + drift)));
  }
  std::int64_t leg(std::int64_t d) {
    if (jitter == 0) return d;
    return d + std::uniform_int_distribution<std::int64_t>(-jitter, jitter)(rng);
  }
  bool lost() { return std::uniform_real_distribution<double>(0, 1)(rng) < drop; }

  /// Runs `seconds` of exchange at 10 Hz from our side; the peer answers at once.
  void run(TimeSync& us, std::int64_t& t, double seconds) {
    const auto end = t + static_cast<std::int64_t>(seconds * kS);
    for (; t < end; t += 10 * kMs) {
      if (!us.request_due(t)) continue;
      const Timesync req = us.make_request(t, 1, 1);
      if (lost()) continue;
      const std::int64_t at_peer = t + leg(d_in);
      Timesync ans;
      ans.tc1 = remote(at_peer);
      ans.ts1 = req.ts1;
      if (lost()) continue;
      const std::int64_t back = at_peer + leg(d_out);
      EXPECT_FALSE(us.handle(ans, 1, 1, back, back).has_value());
    }
  }
};

TEST(TimeSync, AnswersTheVehiclesRequestWithOurTime) {
  TimeSync ts({}, 245);
  Timesync req;
  req.tc1 = 0;
  req.ts1 = 123456789;
  const auto a = ts.handle(req, 1, 1, 10 * kS, 10 * kS + 5);
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(a->tc1, 10 * kS + 5);
  EXPECT_EQ(a->ts1, 123456789);
  EXPECT_EQ(a->target_system, 1);
  EXPECT_EQ(a->target_component, 1);
  EXPECT_EQ(ts.stats().requests_answered, 1u);
  req.target_system = 7;  // for another system
  EXPECT_FALSE(ts.handle(req, 1, 1, 10 * kS, 10 * kS).has_value());
  EXPECT_EQ(ts.stats().foreign, 1u);
}

TEST(TimeSync, FindsTheOffsetOfASymmetricLinkExactly) {
  Link link;
  link.d_out = link.d_in = 100 * kMs;
  TimeSync ts;
  std::int64_t t = 7000 * kS;
  EXPECT_FALSE(ts.synced());
  link.run(ts, t, 0.35);
  EXPECT_FALSE(ts.synced()) << "5 samples are needed";
  link.run(ts, t, 2.0);
  ASSERT_TRUE(ts.synced());
  EXPECT_EQ(ts.offset_ns(), link.start);
  EXPECT_NEAR(ts.rtt_s(), 0.2, 1e-9);
  EXPECT_EQ(ts.local_from_remote_ns(link.remote(t - 110 * kMs)), t - 110 * kMs);
}

TEST(TimeSync, AnAsymmetricLinkShiftsTheOffsetByHalfTheDifferenceButNotAgePlusHalfTheRoundTrip) {
  Link link;
  link.d_out = 100 * kMs;  // what `sitl --delay 0.1` does: only the vehicle's datagrams are late
  link.d_in = 0;
  TimeSync ts;
  std::int64_t t = 7000 * kS;
  link.run(ts, t, 3.0);
  ASSERT_TRUE(ts.synced());
  EXPECT_EQ(ts.offset_ns() - link.start, 50 * kMs);
  // A sample taken at our time s arrives at s + 100 ms; the command sent now acts at once.
  const std::int64_t s = t - 100 * kMs;
  const double age = static_cast<double>(t - ts.local_from_remote_ns(link.remote(s))) * 1e-9;
  EXPECT_NEAR(age, 0.05, 1e-6);
  EXPECT_NEAR(age + ts.rtt_s() / 2, 0.1, 1e-6) << "sample to command effect: exact";
}

TEST(TimeSync, TracksADriftingClockThroughJitterAndLoss) {
  Link link;
  link.d_out = link.d_in = 50 * kMs;
  link.jitter = 5 * kMs;
  link.drop = 0.2;
  link.drift = -50e-6;  // the peer's clock runs 50 ppm slow: our offset grows
  TimeSync ts;
  std::int64_t t = 7000 * kS;
  link.run(ts, t, 120.0);
  ASSERT_TRUE(ts.synced());
  const std::int64_t s = t - 30 * kMs;
  EXPECT_NEAR(static_cast<double>(ts.local_from_remote_ns(link.remote(s)) - s) * 1e-9, 0.0, 1e-3);
  EXPECT_NEAR(ts.drift_ppm(), 50.0, 10.0);
  EXPECT_GT(ts.stats().requests_sent, 1100u);
  EXPECT_LT(ts.stats().answers, ts.stats().requests_sent * 7 / 10);
}

TEST(TimeSync, SkipsQueuedSamplesAndUnmatchedAnswersAndResetsOnAClockJump) {
  Link link;
  link.d_out = link.d_in = 5 * kMs;
  TimeSync ts;
  std::int64_t t = 7000 * kS;
  link.run(ts, t, 1.0);
  ASSERT_TRUE(ts.synced());
  // An answer queued 100 ms on one leg: skipped for its round trip.
  Timesync req = ts.make_request(t, 1, 1);
  Timesync ans;
  ans.ts1 = req.ts1;
  ans.tc1 = link.remote(t + 5 * kMs);
  (void)ts.handle(ans, 1, 1, t + 110 * kMs, t + 110 * kMs);
  EXPECT_EQ(ts.stats().rejected_rtt, 1u);
  EXPECT_EQ(ts.offset_ns(), link.start);
  // An answer to a request we never sent, and the same answer twice.
  ans.ts1 = 42;
  (void)ts.handle(ans, 1, 1, t, t);
  EXPECT_EQ(ts.stats().unmatched, 1u);
  t += kS;
  req = ts.make_request(t, 1, 1);
  ans.ts1 = req.ts1;
  ans.tc1 = link.remote(t + 5 * kMs);
  (void)ts.handle(ans, 1, 1, t + 10 * kMs, t + 10 * kMs);
  (void)ts.handle(ans, 1, 1, t + 10 * kMs, t + 10 * kMs);
  EXPECT_EQ(ts.stats().unmatched, 2u);
  // The vehicle reboots: its clock starts again from 0; five outliers in a row reset the filter.
  t += kS;
  link.start = t - kS;
  link.run(ts, t, 0.45);
  EXPECT_EQ(ts.stats().resets, 1u);
  EXPECT_GE(ts.stats().outliers, 4u);
  link.run(ts, t, 1.0);
  EXPECT_TRUE(ts.synced());
  EXPECT_EQ(ts.offset_ns(), link.start);
}

TEST(TimeSync, AStrayAnswerCannotPoisonItAndASlowerLinkIsTakenInTheEnd) {
  Link link;
  link.d_out = link.d_in = 5 * kMs;
  TimeSync ts;
  std::int64_t t = 7000 * kS;
  link.run(ts, t, 1.0);
  ASSERT_TRUE(ts.synced());
  // An answer naming an empty slot's value: no request of ours.
  Timesync stray;
  stray.tc1 = 5;
  stray.ts1 = std::numeric_limits<std::int64_t>::min();
  (void)ts.handle(stray, 1, 1, t, t);
  EXPECT_EQ(ts.stats().unmatched, 1u);
  EXPECT_NEAR(ts.min_rtt_s(), 0.01, 1e-9);
  // The link becomes 100 ms slower each way for good: skipped at first, then taken.
  link.d_out = link.d_in = 105 * kMs;
  link.run(ts, t, 5.0);
  EXPECT_NEAR(ts.min_rtt_s(), 0.21, 1e-9);
  EXPECT_NEAR(ts.rtt_s(), 0.21, 0.01);  // the filtered one, still on its way
  EXPECT_EQ(ts.offset_ns(), link.start);
}

TEST(TimeSync, RejectsBadParametersByName) {
  TimeSyncParams p;
  p.max_rtt_s = 0;
  try {
    TimeSync ts(p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("max_rtt"), std::string::npos) << e.what();
  }
  p = {};
  p.alpha_final = 2;
  EXPECT_THROW(TimeSync{p}, std::invalid_argument);
}

TEST(TimeSync, AllocatesNothing) {
  Link link;
  link.d_out = link.d_in = 20 * kMs;
  TimeSync ts;
  std::int64_t t = 7000 * kS;
  const test::AllocationCounter counter;
  link.run(ts, t, 5.0);
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_TRUE(ts.synced());
}

}  // namespace
}  // namespace supertwist::mavlink
