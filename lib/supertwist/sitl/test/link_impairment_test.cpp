#include "supertwist/sitl/link_impairment.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "supertwist/mavlink/codec.hpp"
#include "supertwist/mavlink/messages.hpp"

namespace supertwist::sitl {
namespace {

using namespace mavlink;  // the MAVLink vocabulary: messages, codec, PacketIo, Clock

constexpr std::int64_t kMs = 1'000'000;

/// A datagram carrying its sequence number k in its first 4 bytes.
std::vector<std::uint8_t> numbered(std::uint32_t k, std::size_t size = 40) {
  std::vector<std::uint8_t> d(size, 0xAB);
  std::memcpy(d.data(), &k, sizeof k);
  return d;
}

std::uint32_t number_of(const std::uint8_t* d) {
  std::uint32_t k = 0;
  std::memcpy(&k, d, sizeof k);
  return k;
}

/// Submits n datagrams, one every `spacing_ns`, popping as time goes; returns the numbers in the
/// order they came out (with their release time).
struct Out {
  std::vector<std::uint32_t> order;
  std::vector<std::int64_t> latency_ns;  // release - submission
};
Out run(LinkImpairment& li, std::uint32_t n, std::int64_t spacing_ns) {
  Out o;
  std::vector<std::uint8_t> buf(LinkImpairment::kMaxDatagram);
  std::vector<std::int64_t> sent_at(n);
  UdpAddress from;
  auto drain = [&](std::int64_t t) {
    for (std::size_t s = li.pop_due(t, buf, from); s > 0; s = li.pop_due(t, buf, from)) {
      const std::uint32_t k = number_of(buf.data());
      o.order.push_back(k);
      o.latency_ns.push_back(t - sent_at[k]);
    }
  };
  std::int64_t t = 0;
  for (std::uint32_t k = 0; k < n; ++k) {
    sent_at[k] = t;
    const auto d = numbered(k);
    li.submit(d, UdpAddress{0x7f000001, 1234}, t);
    drain(t);
    t += spacing_ns;
  }
  for (int i = 0; i < 20000 && li.queued() > 0; ++i, t += kMs / 10) drain(t);
  return o;
}

TEST(LinkImpairment, PassesEverythingThroughInOrderWhenIdle) {
  LinkImpairment li(ImpairmentParams{});
  const Out o = run(li, 1000, kMs);
  ASSERT_EQ(o.order.size(), 1000U);
  for (std::uint32_t k = 0; k < 1000; ++k) {
    EXPECT_EQ(o.order[k], k);
    EXPECT_EQ(o.latency_ns[k], 0);
  }
  EXPECT_EQ(li.stats().dropped, 0U);
  EXPECT_EQ(li.stats().delayed, 0U);
  EXPECT_EQ(li.stats().released, 1000U);
}

TEST(LinkImpairment, RatesMatchOverManyPackets) {
  ImpairmentParams p;
  p.drop = 0.2;
  p.duplicate = 0.05;
  p.reorder = 0.1;
  p.seed = 42;
  LinkImpairment li(p);
  const std::uint32_t n = 100000;
  const Out o = run(li, n, kMs);
  const ImpairmentStats& s = li.stats();
  // Binomial: sd = sqrt(n p (1-p)); 5 sd is a loose but never-flaky tolerance.
  auto near = [&](std::uint64_t count, double rate, double base) {
    const double sd = std::sqrt(base * rate * (1 - rate));
    EXPECT_NEAR(static_cast<double>(count), base * rate, 5 * sd) << "rate " << rate;
  };
  near(s.dropped, 0.2, n);
  const double kept = static_cast<double>(n - s.dropped);
  near(s.duplicated, 0.05, kept);
  near(s.reordered, 0.1, kept);
  EXPECT_EQ(s.offered, n);
  EXPECT_EQ(s.released, n - s.dropped + s.duplicated);
  EXPECT_EQ(o.order.size(), s.released);
  EXPECT_EQ(s.overflow, 0U);
}

TEST(LinkImpairment, DelayAndJitterWithinBoundsAndOrderKeptWithoutReorder) {
  ImpairmentParams p;
  p.delay_s = 0.05;
  p.jitter_s = 0.01;  // ±10 ms on 1 ms spacing: would reorder if it were not prevented
  p.duplicate = 0.01;
  p.drop = 0.1;
  p.seed = 7;
  LinkImpairment li(p);
  const Out o = run(li, 20000, kMs);
  ASSERT_GT(o.order.size(), 17000U);
  double sum_ms = 0;
  for (std::size_t i = 0; i < o.order.size(); ++i) {
    if (i > 0) {
      ASSERT_LE(o.order[i - 1], o.order[i]) << "order broken at " << i;  // dups: equal
    }
    // delay ± jitter, popped at the first 1 ms drain at or after its release time; the in-order
    // clamp only holds a datagram to an earlier one's release (<= delay + jitter after its own).
    EXPECT_GE(o.latency_ns[i], 40 * kMs - 1);
    EXPECT_LE(o.latency_ns[i], 61 * kMs);
    sum_ms += static_cast<double>(o.latency_ns[i]) * 1e-6;
  }
  // The clamp can only lengthen a delay; with jitter much wider than the spacing the delays bunch
  // towards delay + jitter (the running maximum of 20 overlapping draws).
  const double mean_ms = sum_ms / static_cast<double>(o.order.size());
  EXPECT_GT(mean_ms, 49.5);
  EXPECT_LT(mean_ms, 61.0);
  EXPECT_EQ(li.stats().delayed, li.stats().released);
  EXPECT_EQ(li.stats().reordered, 0U);
}

TEST(LinkImpairment, ReorderLetsLaterDatagramsOvertake) {
  ImpairmentParams p;
  p.reorder = 0.1;
  p.reorder_hold_s = 0.005;
  p.seed = 3;
  LinkImpairment li(p);
  const Out o = run(li, 10000, kMs);
  ASSERT_EQ(o.order.size(), 10000U);
  std::size_t inversions = 0;
  for (std::size_t i = 1; i < o.order.size(); ++i) inversions += o.order[i] < o.order[i - 1];
  // Each held datagram comes out after the ~5 that overtook it: one descent per held datagram.
  EXPECT_NEAR(static_cast<double>(inversions), static_cast<double>(li.stats().reordered),
              0.05 * static_cast<double>(li.stats().reordered) + 5);
  EXPECT_GT(inversions, 800U);
  std::vector<std::uint32_t> sorted = o.order;
  std::sort(sorted.begin(), sorted.end());
  for (std::uint32_t k = 0; k < 10000; ++k) ASSERT_EQ(sorted[k], k);  // nothing lost or made up
}

TEST(LinkImpairment, ReproducibleWithASeedAndDifferentWithAnother) {
  ImpairmentParams p;
  p.drop = 0.2;
  p.duplicate = 0.05;
  p.delay_s = 0.02;
  p.jitter_s = 0.01;
  p.reorder = 0.05;
  p.seed = 99;
  LinkImpairment a(p), b(p);
  const Out oa = run(a, 5000, kMs), ob = run(b, 5000, kMs);
  EXPECT_EQ(oa.order, ob.order);
  EXPECT_EQ(oa.latency_ns, ob.latency_ns);
  p.seed = 100;
  LinkImpairment c(p);
  EXPECT_NE(run(c, 5000, kMs).order, oa.order);
}

TEST(LinkImpairment, FullQueueCountsAndDrops) {
  ImpairmentParams p;
  p.delay_s = 1.0;
  LinkImpairment li(p);
  const std::size_t n = LinkImpairment::kQueueCapacity + 44;
  for (std::uint32_t k = 0; k < n; ++k) li.submit(numbered(k), UdpAddress{}, 0);
  EXPECT_EQ(li.queued(), LinkImpairment::kQueueCapacity);
  EXPECT_EQ(li.stats().overflow, 44U);
  EXPECT_EQ(li.stats().max_queued, LinkImpairment::kQueueCapacity);
  std::vector<std::uint8_t> buf(LinkImpairment::kMaxDatagram);
  UdpAddress from;
  EXPECT_EQ(li.pop_due(999 * kMs, buf, from), 0U);  // not yet
  std::uint32_t k = 0;
  for (std::size_t s = li.pop_due(1000 * kMs, buf, from); s > 0;
       s = li.pop_due(1000 * kMs, buf, from), ++k)
    ASSERT_EQ(number_of(buf.data()), k);  // the first kQueueCapacity, in order
  EXPECT_EQ(k, LinkImpairment::kQueueCapacity);
  // The pool is whole again.
  for (std::uint32_t j = 0; j < LinkImpairment::kQueueCapacity; ++j)
    li.submit(numbered(j), UdpAddress{}, 2000 * kMs);
  EXPECT_EQ(li.stats().overflow, 44U);
}

TEST(LinkImpairment, OversizeIsRefusedForPassThroughAndSenderKept) {
  LinkImpairment li(ImpairmentParams{});
  std::vector<std::uint8_t> big(LinkImpairment::kMaxDatagram + 1, 1);
  EXPECT_FALSE(li.submit(big, UdpAddress{}, 0));
  EXPECT_EQ(li.stats().oversize, 1U);
  const UdpAddress who{0x7f000001, 4242};
  EXPECT_TRUE(li.submit(numbered(5), who, 0));
  std::vector<std::uint8_t> buf(LinkImpairment::kMaxDatagram);
  UdpAddress from;
  EXPECT_EQ(li.pop_due(0, buf, from), 40U);
  EXPECT_EQ(from, who);
}

TEST(LinkImpairment, RejectsOutOfRangeParameters) {
  ImpairmentParams p;
  p.drop = 1.5;
  EXPECT_THROW(LinkImpairment{p}, std::invalid_argument);
  p = {};
  p.delay_s = std::nan("");
  EXPECT_THROW(LinkImpairment{p}, std::invalid_argument);
  p = {};
  p.garbage_bytes = 0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

TEST(ImpairedPacketIo, DelaysOutgoingAndFloodsPeerWithGarbageTheParserRejects) {
  ManualClock clock(0);
  MemoryPacketIo vehicle(UdpAddress{0x7f000001, 14540}), bridge(UdpAddress{0x7f000001, 50000});
  vehicle.connect(&bridge);
  bridge.connect(&vehicle);
  ImpairmentParams p;
  p.delay_s = 0.01;
  p.garbage_rate_hz = 2000;
  p.garbage_bytes = 48;
  ImpairedPacketIo io(vehicle, clock, p);
  Sender sender(1, 1);
  Parser parser;
  std::uint64_t frames = 0, datagrams = 0;
  std::array<std::uint8_t, 2048> buf{};
  for (int ms = 0; ms < 1000; ++ms) {  // 1 s at 1 kHz, a heartbeat every 10 ms
    if (ms % 10 == 0) {
      Heartbeat hb;
      io.send(sender.pack(hb));
    }
    io.service();
    for (UdpReceive r = bridge.poll(buf); r.size > 0; r = bridge.poll(buf)) {
      ++datagrams;
      parser.reset();
      parser.feed(std::span<const std::uint8_t>(buf.data(), r.size),
                  [&](const Frame&) { ++frames; });
    }
    clock.advance(kMs);
  }
  EXPECT_EQ(io.outgoing().stats().delayed, 100U);
  EXPECT_EQ(frames, 99U);  // only the real heartbeats (the last one is still 10 ms away)
  EXPECT_NEAR(static_cast<double>(io.garbage_stats().garbage_sent), 2000.0, 4.0);
  EXPECT_EQ(datagrams, 99 + io.garbage_stats().garbage_sent);
}

TEST(ImpairedPacketIo, ImpairsIncomingWhenAsked) {
  ManualClock clock(0);
  MemoryPacketIo vehicle(UdpAddress{0x7f000001, 14540});
  ImpairmentParams out, in;
  in.drop = 0.5;
  in.seed = 11;
  ImpairedPacketIo io(vehicle, clock, out, &in);
  const UdpAddress peer{0x7f000001, 50000};
  std::array<std::uint8_t, 2048> buf{};
  std::uint64_t got = 0;
  for (std::uint32_t k = 0; k < 2000; ++k) {
    vehicle.inject(numbered(k), peer);
    for (UdpReceive r = io.poll(buf); r.size > 0; r = io.poll(buf)) {
      EXPECT_EQ(r.from, peer);
      ++got;
    }
    clock.advance(kMs);
  }
  ASSERT_NE(io.incoming(), nullptr);
  EXPECT_EQ(got, 2000 - io.incoming()->stats().dropped);
  EXPECT_NEAR(static_cast<double>(got), 1000.0, 5 * std::sqrt(500.0));
}

}  // namespace
}  // namespace supertwist::sitl
