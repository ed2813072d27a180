#include "supertwist/mavlink/udp_link.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <ctime>
#include <stdexcept>
#include <utility>

namespace supertwist::mavlink {
namespace {

[[noreturn]] void bad_url(std::string_view url, const std::string& why) {
  throw std::invalid_argument("bad UDP address '" + std::string(url) + "': " + why +
                              " (expected udp://HOST:PORT, e.g. udp://127.0.0.1:14580)");
}

sockaddr_in to_sockaddr(const UdpAddress& a) noexcept {
  sockaddr_in s{};
  s.sin_family = AF_INET;
  s.sin_port = htons(a.port);
  s.sin_addr.s_addr = htonl(a.ipv4);
  return s;
}

UdpAddress from_sockaddr(const sockaddr_in& s) noexcept {
  return {ntohl(s.sin_addr.s_addr), ntohs(s.sin_port)};
}

std::string errno_text(int e) { return std::string(std::strerror(e)); }

int open_socket() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error("cannot open a UDP socket: " + errno_text(errno));
  // The kernel stamps each datagram's arrival (CLOCK_REALTIME); recv() converts it to
  // CLOCK_MONOTONIC. Where the option is refused, arrivals are simply unstamped (rx_ns = -1).
  const int on = 1;
  (void)::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on);
  return fd;
}

UdpAddress bind_socket(int fd, const UdpAddress& local) {
  const sockaddr_in s = to_sockaddr(local);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&s), sizeof s) != 0) {
    const int e = errno;
    ::close(fd);
    throw std::runtime_error("cannot bind UDP socket to " + local.to_string() + ": " +
                             errno_text(e));
  }
  sockaddr_in bound{};
  socklen_t len = sizeof bound;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&bound), &len);
  return from_sockaddr(bound);
}

}  // namespace

std::string UdpAddress::to_string() const {
  return std::to_string((ipv4 >> 24) & 0xFFU) + "." + std::to_string((ipv4 >> 16) & 0xFFU) + "." +
         std::to_string((ipv4 >> 8) & 0xFFU) + "." + std::to_string(ipv4 & 0xFFU) + ":" +
         std::to_string(port);
}

std::uint32_t parse_ipv4(std::string_view host) {
  const std::string h(host == "localhost" ? std::string_view("127.0.0.1") : host);
  in_addr addr{};
  if (::inet_pton(AF_INET, h.c_str(), &addr) != 1) {
    throw std::invalid_argument("'" + std::string(host) +
                                "' is not an IPv4 address (expected A.B.C.D, e.g. 127.0.0.1 or "
                                "0.0.0.0 for every interface)");
  }
  return ntohl(addr.s_addr);
}

UdpAddress parse_udp_url(std::string_view url) {
  constexpr std::string_view kScheme = "udp://";
  if (url.substr(0, kScheme.size()) != kScheme) {
    const auto sep = url.find("://");
    bad_url(url, sep == std::string_view::npos
                     ? std::string("missing the udp:// scheme")
                     : "unsupported scheme '" + std::string(url.substr(0, sep)) + "'");
  }
  const std::string_view rest = url.substr(kScheme.size());
  if (!rest.empty() && rest.front() == '[') bad_url(url, "IPv6 addresses are not supported");
  const auto colon = rest.rfind(':');
  if (colon == std::string_view::npos) bad_url(url, "missing ':PORT'");
  const std::string_view host = rest.substr(0, colon);
  const std::string_view port_text = rest.substr(colon + 1);
  if (host.find(':') != std::string_view::npos) bad_url(url, "IPv6 addresses are not supported");
  if (host.find('/') != std::string_view::npos) bad_url(url, "a path is not allowed");
  if (port_text.empty()) bad_url(url, "missing port number");
  unsigned long port = 0;
  const auto [end, ec] =
      std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
  if (ec != std::errc() || end != port_text.data() + port_text.size()) {
    bad_url(url, "port '" + std::string(port_text) + "' is not a number");
  }
  if (port == 0 || port > 65535) {
    bad_url(url, "port " + std::string(port_text) + " is out of range 1..65535");
  }
  UdpAddress a;
  a.port = static_cast<std::uint16_t>(port);
  if (host.empty()) return a;  // any address
  const std::string host_s(host == "localhost" ? std::string_view("127.0.0.1") : host);
  in_addr addr{};
  if (::inet_pton(AF_INET, host_s.c_str(), &addr) == 1) {
    a.ipv4 = ntohl(addr.s_addr);
    return a;
  }
  // Not dotted-quad: a name. Reject what cannot be one before asking the resolver.
  for (const char c : host_s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '-' || c == '.';
    if (!ok) bad_url(url, "host '" + host_s + "' is not an IPv4 address or host name");
  }
  if (host_s.find_first_not_of("0123456789.") == std::string::npos) {
    bad_url(url, "host '" + host_s + "' is not a valid IPv4 address");
  }
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* res = nullptr;
  const int rc = ::getaddrinfo(host_s.c_str(), nullptr, &hints, &res);
  if (rc != 0 || res == nullptr) {
    bad_url(url, "cannot resolve host '" + host_s + "': " + ::gai_strerror(rc));
  }
  a.ipv4 = ntohl(reinterpret_cast<const sockaddr_in*>(res->ai_addr)->sin_addr.s_addr);
  ::freeaddrinfo(res);
  return a;
}

UdpLink::UdpLink(int fd, bool listener, const UdpAddress& local, const UdpAddress& peer,
                 bool has_peer)
    : fd_(fd),
      listener_(listener),
      has_peer_(has_peer),
      follow_sender_(listener),
      local_(local),
      peer_(peer) {}

UdpLink UdpLink::listen(const UdpAddress& local) {
  const int fd = open_socket();
  const UdpAddress bound = bind_socket(fd, local);
  return UdpLink(fd, true, bound, {}, false);
}

UdpLink UdpLink::connect(const UdpAddress& remote, const UdpAddress& local) {
  if (remote.ipv4 == 0) {
    throw std::invalid_argument("UdpLink::connect: remote " + remote.to_string() +
                                " has no host (0.0.0.0 is only valid to listen)");
  }
  if (remote.port == 0) throw std::invalid_argument("UdpLink::connect: remote port 0");
  if (is_loopback(local.ipv4) && !is_loopback(remote.ipv4)) {
    throw std::invalid_argument("local address " + local.to_string() +
                                " is loopback and cannot reach " + remote.to_string() +
                                " on another host (bind to 0.0.0.0 or that interface's address)");
  }
  const int fd = open_socket();
  const UdpAddress bound = bind_socket(fd, local);
  return UdpLink(fd, false, bound, remote, true);
}

UdpLink::UdpLink(UdpLink&& o) noexcept
    : fd_(std::exchange(o.fd_, -1)),
      listener_(o.listener_),
      has_peer_(o.has_peer_),
      follow_sender_(o.follow_sender_),
      local_(o.local_),
      peer_(o.peer_),
      last_sender_(o.last_sender_),
      stats_(o.stats_) {}

UdpLink& UdpLink::operator=(UdpLink&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(o.fd_, -1);
    listener_ = o.listener_;
    has_peer_ = o.has_peer_;
    follow_sender_ = o.follow_sender_;
    local_ = o.local_;
    peer_ = o.peer_;
    last_sender_ = o.last_sender_;
    stats_ = o.stats_;
  }
  return *this;
}

UdpLink::~UdpLink() {
  if (fd_ >= 0) ::close(fd_);
}

bool UdpLink::send(std::span<const std::uint8_t> datagram) noexcept {
  if (!has_peer_ || fd_ < 0) {
    ++stats_.send_errors;
    return false;
  }
  const sockaddr_in to = to_sockaddr(peer_);
  const ssize_t n = ::sendto(fd_, datagram.data(), datagram.size(), MSG_DONTWAIT | MSG_NOSIGNAL,
                             reinterpret_cast<const sockaddr*>(&to), sizeof to);
  if (n < 0 || static_cast<std::size_t>(n) != datagram.size()) {
    ++stats_.send_errors;
    return false;
  }
  ++stats_.datagrams_sent;
  stats_.bytes_sent += datagram.size();
  return true;
}

UdpReceive UdpLink::recv(std::span<std::uint8_t> buffer,
                         std::chrono::microseconds timeout) noexcept {
  UdpReceive r;
  if (fd_ < 0) {
    r.error = EBADF;
    return r;
  }
  pollfd p{fd_, POLLIN, 0};
  // poll() takes whole milliseconds; round up so that a short timeout still waits.
  const auto us = timeout.count() < 0 ? 0 : timeout.count();
  const int ms = static_cast<int>((us + 999) / 1000);
  const int ready = ::poll(&p, 1, ms);
  if (ready < 0) {
    if (errno != EINTR) r.error = errno;  // a signal (Ctrl-C) is a plain timeout
    return r;
  }
  if (ready == 0) return r;
  sockaddr_in from{};
  iovec iov{buffer.data(), buffer.size()};
  alignas(cmsghdr) std::array<char, CMSG_SPACE(sizeof(timespec))> control{};
  msghdr msg{};
  msg.msg_name = &from;
  msg.msg_namelen = sizeof from;
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control.data();
  msg.msg_controllen = control.size();
  const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT | MSG_TRUNC);
  if (n < 0) {
    if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) r.error = errno;
    return r;
  }
  r.received = true;
  r.from = from_sockaddr(from);
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level != SOL_SOCKET || c->cmsg_type != SCM_TIMESTAMPNS) continue;
    timespec rx{};
    std::memcpy(&rx, CMSG_DATA(c), sizeof rx);
    timespec real{}, mono{};
    ::clock_gettime(CLOCK_REALTIME, &real);
    ::clock_gettime(CLOCK_MONOTONIC, &mono);
    const auto ns = [](const timespec& t) {
      return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
    };
    // How long ago it arrived, on the wall clock, taken back from the monotonic clock now (an
    // adjustment of the wall clock in between would show as a wrong age; never in the future).
    r.rx_ns = ns(mono) - std::max<std::int64_t>(0, ns(real) - ns(rx));
  }
  r.truncated = static_cast<std::size_t>(n) > buffer.size();
  r.size = r.truncated ? buffer.size() : static_cast<std::size_t>(n);
  ++stats_.datagrams_received;
  stats_.bytes_received += r.size;
  if (r.truncated) ++stats_.truncated;
  last_sender_ = r.from;
  if (follow_sender_) {
    peer_ = r.from;
    has_peer_ = true;
  }
  return r;
}

void UdpLink::set_peer(const UdpAddress& peer) noexcept {
  peer_ = peer;
  has_peer_ = true;
  follow_sender_ = false;
}

void UdpLink::clear_peer() noexcept {
  peer_ = {};
  has_peer_ = false;
  follow_sender_ = false;
}

}  // namespace supertwist::mavlink
