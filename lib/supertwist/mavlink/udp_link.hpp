// UDP transport for MAVLink, addressed as udp://HOST:PORT like PX4 and MAVSDK.
//
// Two roles:
//  - listener (the vehicle side, like PX4 SITL's offboard port 14580): bound to HOST:PORT, it
//    answers the latest peer it has heard from, until the caller fixes the peer (set_peer(): a
//    vehicle locked to its client) or drops it (clear_peer(): send() has nowhere to go, and the
//    listener no longer follows senders); before anything arrived, send() has nowhere to go.
//  - client (the bridge): sends to the remote HOST:PORT from a local address (0.0.0.0: every
//    interface; 127.0.0.1, `fly`'s default, cannot be reached from another host) and an ephemeral
//    (or given) port, and remembers who it receives from, so that the caller can accept only its
//    vehicle.
// The socket is non-blocking; recv() waits with poll() for at most its timeout, which makes it
// usable as the wait of a 200 Hz loop. send() and recv() do not allocate. IPv4 only.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace supertwist::mavlink {

/// An IPv4 UDP address, host byte order.
struct UdpAddress {
  std::uint32_t ipv4 = 0;  ///< 0 = any (0.0.0.0).
  std::uint16_t port = 0;
  bool operator==(const UdpAddress&) const noexcept = default;
  /// "A.B.C.D:PORT".
  [[nodiscard]] std::string to_string() const;
};

/// True for 127.0.0.0/8.
[[nodiscard]] constexpr bool is_loopback(std::uint32_t ipv4) noexcept {
  return (ipv4 >> 24) == 127U;
}

/// Parses a bare IPv4 address ("127.0.0.1", "0.0.0.0", "localhost"). Throws
/// std::invalid_argument naming the text.
std::uint32_t parse_ipv4(std::string_view host);

/// Parses "udp://HOST:PORT". HOST is a dotted IPv4 address, "localhost", a name resolved to IPv4,
/// or empty ("udp://:14540") for any address (listeners only). PORT is 1..65535.
/// Throws std::invalid_argument naming the URL and what is wrong with it.
UdpAddress parse_udp_url(std::string_view url);

/// Outcome of one recv().
struct UdpReceive {
  /// A datagram was read (possibly an empty one: size 0); false on timeout or error.
  bool received = false;
  std::size_t size = 0;    ///< Bytes received; 0 for an empty datagram, a timeout or an error.
  UdpAddress from{};       ///< Sender of the datagram.
  bool truncated = false;  ///< The datagram was larger than the buffer; the rest is lost.
  int error = 0;           ///< errno of a failed poll/recvmsg, 0 otherwise.
  /// When the datagram arrived, CLOCK_MONOTONIC [ns], from the kernel's receive timestamp; -1
  /// when unknown (no timestamp, or a PacketIo without one): the reader takes its own time.
  std::int64_t rx_ns = -1;
};

/// Counters of the link.
struct UdpStats {
  std::uint64_t datagrams_sent = 0;
  std::uint64_t datagrams_received = 0;
  std::uint64_t bytes_sent = 0;
  std::uint64_t bytes_received = 0;
  std::uint64_t send_errors = 0;  ///< Refused by the OS (would block, unreachable) or no peer.
  std::uint64_t truncated = 0;
};

class UdpLink {
 public:
  /// Binds to `local` (the vehicle side; port 0 = ephemeral, see local()). Throws
  /// std::runtime_error if the socket cannot be opened or bound (e.g. the port is taken).
  static UdpLink listen(const UdpAddress& local);
  /// Sends to `remote` (whose address must not be 0.0.0.0) from `local` (address 0 = any
  /// interface, port 0 = ephemeral). Throws std::runtime_error if it cannot be bound, and
  /// std::invalid_argument if a loopback `local` cannot reach a `remote` on another host.
  static UdpLink connect(const UdpAddress& remote, const UdpAddress& local);
  /// connect() from any interface (0.0.0.0) and `local_port`.
  static UdpLink connect(const UdpAddress& remote, std::uint16_t local_port = 0) {
    return connect(remote, UdpAddress{0, local_port});
  }
  /// From a URL: listen(parse_udp_url(url)) or connect(parse_udp_url(url)).
  static UdpLink listen(std::string_view url) { return listen(parse_udp_url(url)); }
  static UdpLink connect(std::string_view url) { return connect(parse_udp_url(url)); }

  UdpLink(UdpLink&& other) noexcept;
  UdpLink& operator=(UdpLink&& other) noexcept;
  UdpLink(const UdpLink&) = delete;
  UdpLink& operator=(const UdpLink&) = delete;
  ~UdpLink();

  /// Sends one datagram to the peer. False if there is no peer yet or the OS refused it
  /// (counted in stats().send_errors); never blocks.
  bool send(std::span<const std::uint8_t> datagram) noexcept;
  /// Waits up to `timeout` (0 = just look) for one datagram and reads it into `buffer`.
  /// A listener adopts the sender as its peer.
  UdpReceive recv(std::span<std::uint8_t> buffer, std::chrono::microseconds timeout) noexcept;
  /// From now on send() goes to `peer` only; a listener stops following the latest sender.
  void set_peer(const UdpAddress& peer) noexcept;
  /// No peer: send() fails until set_peer(); a listener no longer follows the latest sender.
  void clear_peer() noexcept;

  [[nodiscard]] bool has_peer() const noexcept { return has_peer_; }
  /// Where send() goes: the remote of a client, the latest sender for a listener.
  [[nodiscard]] const UdpAddress& peer() const noexcept { return peer_; }
  /// Sender of the latest datagram received (any role); valid once something arrived.
  [[nodiscard]] const UdpAddress& last_sender() const noexcept { return last_sender_; }
  /// The bound local address (port resolved when it was ephemeral).
  [[nodiscard]] const UdpAddress& local() const noexcept { return local_; }
  [[nodiscard]] bool is_listener() const noexcept { return listener_; }
  [[nodiscard]] const UdpStats& stats() const noexcept { return stats_; }
  /// The socket, to wait on several links with one poll().
  [[nodiscard]] int fd() const noexcept { return fd_; }

 private:
  UdpLink(int fd, bool listener, const UdpAddress& local, const UdpAddress& peer, bool has_peer);
  int fd_ = -1;
  bool listener_ = false;
  bool has_peer_ = false;
  bool follow_sender_ = false;  ///< A listener that has not been told its peer.
  UdpAddress local_{};
  UdpAddress peer_{};
  UdpAddress last_sender_{};
  UdpStats stats_{};
};

}  // namespace supertwist::mavlink
