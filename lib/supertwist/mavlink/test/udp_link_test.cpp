#include "supertwist/mavlink/udp_link.hpp"

#include <gtest/gtest.h>
#include <poll.h>

#include <array>
#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>

#include "alloc_counter.hpp"
#include "supertwist/mavlink/codec.hpp"
#include "supertwist/mavlink/link_io.hpp"

namespace supertwist::mavlink {
namespace {

using namespace std::chrono_literals;
constexpr std::uint32_t kLoopback = 0x7F000001;

TEST(UdpUrl, ParsesHostAndPort) {
  EXPECT_EQ(parse_udp_url("udp://127.0.0.1:14540"), (UdpAddress{kLoopback, 14540}));
  EXPECT_EQ(parse_udp_url("udp://localhost:14550"), (UdpAddress{kLoopback, 14550}));
  EXPECT_EQ(parse_udp_url("udp://:14540"), (UdpAddress{0, 14540}));
  EXPECT_EQ(parse_udp_url("udp://0.0.0.0:1"), (UdpAddress{0, 1}));
  EXPECT_EQ(parse_udp_url("udp://192.168.1.20:65535"), (UdpAddress{0xC0A80114, 65535}));
  EXPECT_EQ(parse_udp_url("udp://127.0.0.1:14540").to_string(), "127.0.0.1:14540");
}

void expect_bad(const std::string& url, const std::string& why) {
  try {
    (void)parse_udp_url(url);
    ADD_FAILURE() << url << " was accepted";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(url), std::string::npos) << msg;
    EXPECT_NE(msg.find(why), std::string::npos) << url << ": " << msg;
  }
}

TEST(UdpUrl, RejectsBadUrlsWithAClearReason) {
  expect_bad("127.0.0.1:14540", "missing the udp:// scheme");
  expect_bad("tcp://127.0.0.1:5760", "unsupported scheme 'tcp'");
  expect_bad("serial:///dev/ttyACM0", "unsupported scheme 'serial'");
  expect_bad("udp://127.0.0.1", "missing ':PORT'");
  expect_bad("udp://127.0.0.1:", "missing port number");
  expect_bad("udp://127.0.0.1:abc", "is not a number");
  expect_bad("udp://127.0.0.1:14540x", "is not a number");
  expect_bad("udp://127.0.0.1:-1", "is not a number");
  expect_bad("udp://127.0.0.1:0", "out of range 1..65535");
  expect_bad("udp://127.0.0.1:70000", "out of range 1..65535");
  expect_bad("udp://300.1.1.1:14540", "not a valid IPv4 address");
  expect_bad("udp://1.2.3:14540", "not a valid IPv4 address");
  expect_bad("udp://[::1]:14540", "IPv6");
  expect_bad("udp://host name:14540", "not an IPv4 address or host name");
  expect_bad("udp://127.0.0.1:14540/path", "is not a number");
  expect_bad("", "missing the udp:// scheme");
}

TEST(UdpLink, ClientAndListenerTalkOnLoopback) {
  UdpLink vehicle = UdpLink::listen(UdpAddress{kLoopback, 0});
  ASSERT_NE(vehicle.local().port, 0);
  EXPECT_TRUE(vehicle.is_listener());
  EXPECT_FALSE(vehicle.has_peer());
  std::array<std::uint8_t, 8> hello{1, 2, 3, 4, 5, 6, 7, 8};
  EXPECT_FALSE(vehicle.send(hello));  // nobody to talk to yet
  EXPECT_EQ(vehicle.stats().send_errors, 1u);

  UdpLink bridge = UdpLink::connect(vehicle.local());
  ASSERT_TRUE(bridge.send(hello));
  std::array<std::uint8_t, 64> buf{};
  const UdpReceive r = vehicle.recv(buf, 1s);
  ASSERT_EQ(r.size, hello.size());
  EXPECT_EQ(r.from.port, bridge.local().port);
  EXPECT_EQ(r.from.ipv4, kLoopback);
  EXPECT_TRUE(vehicle.has_peer());
  EXPECT_EQ(vehicle.peer(), r.from);

  ASSERT_TRUE(vehicle.send(std::span<const std::uint8_t>(hello).first(3)));
  const UdpReceive back = bridge.recv(buf, 1s);
  ASSERT_EQ(back.size, 3u);
  EXPECT_EQ(bridge.last_sender(), vehicle.local());
  EXPECT_EQ(bridge.peer(), vehicle.local());
  EXPECT_EQ(bridge.stats().datagrams_received, 1u);
  EXPECT_EQ(bridge.stats().datagrams_sent, 1u);
}

TEST(UdpLink, StampsEachArrivalOnTheMonotonicClock) {
  UdpLink vehicle = UdpLink::listen(UdpAddress{kLoopback, 0});
  UdpLink bridge = UdpLink::connect(vehicle.local());
  std::array<std::uint8_t, 4> hello{1, 2, 3, 4};
  const std::int64_t before = monotonic_now_ns();
  ASSERT_TRUE(bridge.send(hello));
  // Wait until the datagram is in the socket: a loaded or virtualised kernel may deliver a
  // loopback datagram some time after send() returns, and its stamp is its delivery.
  pollfd p{vehicle.fd(), POLLIN, 0};
  ASSERT_EQ(::poll(&p, 1, 1000), 1) << "the datagram never arrived";
  const std::int64_t arrived = monotonic_now_ns();
  std::this_thread::sleep_for(30ms);  // it waits in the socket: its arrival is not when it is read
  std::array<std::uint8_t, 16> buf{};
  const UdpReceive r = vehicle.recv(buf, 1s);
  const std::int64_t read = monotonic_now_ns();
  ASSERT_TRUE(r.received);
  ASSERT_GE(r.rx_ns, 0) << "the kernel gave no receive timestamp";
  EXPECT_GE(r.rx_ns, before - 1'000'000);
  EXPECT_LE(r.rx_ns, arrived + 1'000'000) << "stamped after the socket said it held the datagram";
  EXPECT_LE(r.rx_ns, read - 25'000'000) << "the arrival, not the read, 30 ms later";
}

TEST(UdpLink, ConnectsFromAUrl) {
  UdpLink vehicle = UdpLink::listen(UdpAddress{kLoopback, 0});
  UdpLink bridge = UdpLink::connect("udp://127.0.0.1:" + std::to_string(vehicle.local().port));
  EXPECT_EQ(bridge.peer(), vehicle.local());
  std::array<std::uint8_t, 1> one{42};
  ASSERT_TRUE(bridge.send(one));
  std::array<std::uint8_t, 4> buf{};
  EXPECT_EQ(vehicle.recv(buf, 1s).size, 1u);
  EXPECT_EQ(buf[0], 42);
}

TEST(UdpLink, RecvTimesOutWithinTheRequestedTime) {
  UdpLink link = UdpLink::listen(UdpAddress{kLoopback, 0});
  std::array<std::uint8_t, 16> buf{};
  const auto t0 = std::chrono::steady_clock::now();
  const UdpReceive r = link.recv(buf, 20ms);
  const auto dt = std::chrono::steady_clock::now() - t0;
  EXPECT_EQ(r.size, 0u);
  EXPECT_EQ(r.error, 0);
  EXPECT_GE(dt, 19ms);
  EXPECT_LT(dt, 200ms);
  const auto t1 = std::chrono::steady_clock::now();
  EXPECT_EQ(link.recv(buf, 0us).size, 0u);  // zero timeout: just look
  EXPECT_LT(std::chrono::steady_clock::now() - t1, 5ms);
}

TEST(UdpLink, AnEmptyDatagramIsReceivedNotATimeout) {
  UdpLink vehicle = UdpLink::listen(UdpAddress{kLoopback, 0});
  UdpLink bridge = UdpLink::connect(vehicle.local());
  ASSERT_TRUE(bridge.send(std::span<const std::uint8_t>()));
  std::array<std::uint8_t, 1> one{7};
  ASSERT_TRUE(bridge.send(one));
  std::array<std::uint8_t, 16> buf{};
  const UdpReceive r = vehicle.recv(buf, 1s);
  EXPECT_TRUE(r.received);
  EXPECT_EQ(r.size, 0u);
  EXPECT_EQ(r.from.port, bridge.local().port);
  const UdpReceive next = vehicle.recv(buf, 1s);  // what came after it is still there
  EXPECT_TRUE(next.received);
  EXPECT_EQ(next.size, 1u);
  EXPECT_FALSE(vehicle.recv(buf, 0us).received);  // nothing more: not received
  EXPECT_EQ(vehicle.stats().datagrams_received, 2u);
}

TEST(UdpLink, AListenerToldItsPeerNoLongerFollowsOtherSenders) {
  UdpLink vehicle = UdpLink::listen(UdpAddress{kLoopback, 0});
  UdpLink client = UdpLink::connect(vehicle.local());
  UdpLink stranger = UdpLink::connect(vehicle.local());
  std::array<std::uint8_t, 1> one{1};
  std::array<std::uint8_t, 16> buf{};
  ASSERT_TRUE(client.send(one));
  ASSERT_TRUE(vehicle.recv(buf, 1s).received);
  vehicle.set_peer(vehicle.last_sender());
  ASSERT_TRUE(stranger.send(one));
  ASSERT_TRUE(vehicle.recv(buf, 1s).received);
  EXPECT_EQ(vehicle.last_sender().port, stranger.local().port);
  EXPECT_EQ(vehicle.peer().port, client.local().port) << "the stranger took the peer over";
  ASSERT_TRUE(vehicle.send(one));
  EXPECT_TRUE(client.recv(buf, 1s).received);
  EXPECT_FALSE(stranger.recv(buf, 50ms).received);
  vehicle.clear_peer();
  EXPECT_FALSE(vehicle.has_peer());
  ASSERT_TRUE(stranger.send(one));
  ASSERT_TRUE(vehicle.recv(buf, 1s).received);
  EXPECT_FALSE(vehicle.has_peer()) << "cleared: not following senders either";
  EXPECT_FALSE(vehicle.send(one));
}

TEST(UdpLink, BindsTheLocalAddressItIsGiven) {
  UdpLink vehicle = UdpLink::listen(UdpAddress{kLoopback, 0});
  UdpLink bridge = UdpLink::connect(vehicle.local(), UdpAddress{kLoopback, 0});
  EXPECT_EQ(bridge.local().ipv4, kLoopback);
  EXPECT_NE(bridge.local().port, 0);
  EXPECT_EQ(parse_ipv4("0.0.0.0"), 0u);
  EXPECT_EQ(parse_ipv4("localhost"), kLoopback);
  EXPECT_THROW(parse_ipv4("300.1.1.1"), std::invalid_argument);
  EXPECT_THROW(parse_ipv4("eth0"), std::invalid_argument);
  EXPECT_TRUE(is_loopback(0x7F000105));
  EXPECT_FALSE(is_loopback(0xC0A80001));
  // A loopback socket cannot reach another host: said at once, not discovered in flight.
  try {
    (void)UdpLink::connect(UdpAddress{0xC0A80002, 14580}, UdpAddress{kLoopback, 0});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("is loopback and cannot reach 192.168.0.2:14580"),
              std::string::npos)
        << e.what();
  }
}

TEST(UdpLink, FlagsADatagramLargerThanTheBuffer) {
  UdpLink vehicle = UdpLink::listen(UdpAddress{kLoopback, 0});
  UdpLink bridge = UdpLink::connect(vehicle.local());
  std::array<std::uint8_t, 100> big{};
  ASSERT_TRUE(bridge.send(big));
  std::array<std::uint8_t, 10> small{};
  const UdpReceive r = vehicle.recv(small, 1s);
  EXPECT_TRUE(r.truncated);
  EXPECT_EQ(r.size, 10u);
  EXPECT_EQ(vehicle.stats().truncated, 1u);
}

TEST(UdpLink, RefusesToBindATakenPortOrConnectToNowhere) {
  UdpLink a = UdpLink::listen(UdpAddress{kLoopback, 0});
  EXPECT_THROW(UdpLink::listen(a.local()), std::runtime_error);
  EXPECT_THROW(UdpLink::connect(UdpAddress{0, 14540}), std::invalid_argument);
  EXPECT_THROW(UdpLink::connect("udp://:14540"), std::invalid_argument);
}

TEST(UdpLink, MavlinkFramesCrossTheLinkWithoutAllocating) {
  UdpLink vehicle = UdpLink::listen(UdpAddress{kLoopback, 0});
  UdpLink bridge = UdpLink::connect(vehicle.local());
  Sender tx(255, 190);
  Parser rx;
  std::array<std::uint8_t, 2048> buf{};
  SetAttitudeTarget sp;
  sp.type_mask = kAttitudeTargetIgnoreAttitude;
  std::uint64_t got = 0;
  const test::AllocationCounter counter;
  for (int i = 0; i < 200; ++i) {
    sp.thrust = 0.001f * static_cast<float>(i);
    ASSERT_TRUE(bridge.send(tx.pack(sp)));
    const UdpReceive r = vehicle.recv(buf, 1s);
    ASSERT_GT(r.size, 0u);
    rx.feed(std::span<const std::uint8_t>(buf.data(), r.size), [&](const Frame& f) {
      SetAttitudeTarget m;
      if (decode(f, m) && m.thrust == sp.thrust) ++got;
    });
  }
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_EQ(got, 200u);
  EXPECT_EQ(rx.stats().rejected(), 0u);
}

}  // namespace
}  // namespace supertwist::mavlink
