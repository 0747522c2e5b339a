#include "remedi/hal/udp_socket.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <utility>

namespace remedi::hal {
namespace {

sockaddr_in toSockaddr(const UdpAddress& a) {
  sockaddr_in s{};
  s.sin_family = AF_INET;
  s.sin_addr.s_addr = htonl(a.ipv4);
  s.sin_port = htons(a.port);
  return s;
}

UdpAddress fromSockaddr(const sockaddr_in& s) {
  return UdpAddress{ntohl(s.sin_addr.s_addr), ntohs(s.sin_port)};
}

}  // namespace

std::string toString(const UdpAddress& a) {
  return std::to_string((a.ipv4 >> 24) & 0xFFu) + "." + std::to_string((a.ipv4 >> 16) & 0xFFu) +
         "." + std::to_string((a.ipv4 >> 8) & 0xFFu) + "." + std::to_string(a.ipv4 & 0xFFu) + ":" +
         std::to_string(a.port);
}

bool parseHostPort(std::string_view text, std::string_view what, std::string& host,
                   std::uint16_t& port, std::string& error, bool allow_zero_port) {
  const auto fail = [&] {
    error = std::string(what) + ": expected HOST:PORT with PORT in " +
            (allow_zero_port ? "0" : "1") + "..65535, got '" + std::string(text) + "'";
    return false;
  };
  const auto colon = text.rfind(':');
  if (colon == std::string_view::npos || colon == 0 || colon + 1 == text.size()) return fail();
  const std::string_view digits = text.substr(colon + 1);
  unsigned value = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (ec != std::errc() || end != digits.data() + digits.size() || value > 65535 ||
      (value == 0 && !allow_zero_port)) {
    return fail();
  }
  host = std::string(text.substr(0, colon));
  port = static_cast<std::uint16_t>(value);
  return true;
}

bool resolveIpv4(const std::string& host, std::uint16_t port, UdpAddress& out, std::string& error) {
  if (host.empty() || host == "0.0.0.0") {
    out = UdpAddress{0, port};
    return true;
  }
  in_addr parsed{};
  if (inet_pton(AF_INET, host.c_str(), &parsed) == 1) {
    out = UdpAddress{ntohl(parsed.s_addr), port};
    return true;
  }
  // Reject what cannot be a host name before asking the resolver (no lookup is sent).
  for (char ch : host) {
    const bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') ||
                    (ch >= '0' && ch <= '9') || ch == '.' || ch == '-';
    if (!ok) {
      error = "host: expected an IPv4 address or a host name, got '" + host + "'";
      return false;
    }
  }
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* found = nullptr;
  const int rc = getaddrinfo(host.c_str(), nullptr, &hints, &found);
  if (rc != 0 || found == nullptr) {
    error = "host '" + host + "': expected a resolvable IPv4 host name, got " +
            (rc != 0 ? std::string(gai_strerror(rc)) : std::string("no address"));
    return false;
  }
  sockaddr_in s{};
  std::memcpy(&s, found->ai_addr, sizeof(s));
  freeaddrinfo(found);
  out = UdpAddress{ntohl(s.sin_addr.s_addr), port};
  return true;
}

UdpSocket::UdpSocket(UdpSocket&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)), last_errno_(other.last_errno_), local_(other.local_) {}

UdpSocket& UdpSocket::operator=(UdpSocket&& other) noexcept {
  if (this != &other) {
    close();
    fd_ = std::exchange(other.fd_, -1);
    last_errno_ = other.last_errno_;
    local_ = other.local_;
  }
  return *this;
}

bool UdpSocket::open(const UdpAddress& local, std::string& error) {
  close();
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) {
    error = std::string("socket(): ") + std::strerror(errno);
    return false;
  }
  const sockaddr_in s = toSockaddr(local);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&s), sizeof(s)) != 0) {
    error = "bind " + toString(local) + ": " + std::strerror(errno);
    close();
    return false;
  }
  sockaddr_in bound{};
  socklen_t len = sizeof(bound);
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &len) != 0) {
    error = std::string("getsockname(): ") + std::strerror(errno);
    close();
    return false;
  }
  local_ = fromSockaddr(bound);
  return true;
}

int UdpSocket::setReceiveBuffer(int bytes) {
  if (fd_ < 0) return 0;
  if (::setsockopt(fd_, SOL_SOCKET, SO_RCVBUFFORCE, &bytes, sizeof bytes) != 0) {
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &bytes, sizeof bytes);
  }
  int granted = 0;
  socklen_t len = sizeof granted;
  ::getsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &granted, &len);
  return granted;
}

void UdpSocket::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

bool UdpSocket::sendTo(std::span<const std::uint8_t> bytes, const UdpAddress& to) {
  const sockaddr_in s = toSockaddr(to);
  const ssize_t n = ::sendto(fd_, bytes.data(), bytes.size(), MSG_DONTWAIT,
                             reinterpret_cast<const sockaddr*>(&s), sizeof(s));
  if (n < 0) {
    last_errno_ = errno;
    return false;
  }
  return static_cast<std::size_t>(n) == bytes.size();
}

UdpSocket::Receive UdpSocket::receiveFrom(std::span<std::uint8_t> buffer, std::size_t& size,
                                          UdpAddress& from) {
  sockaddr_in s{};
  socklen_t len = sizeof(s);
  // MSG_TRUNC: the return value is the datagram's real length, so oversize ones are seen.
  const ssize_t n = ::recvfrom(fd_, buffer.data(), buffer.size(), MSG_DONTWAIT | MSG_TRUNC,
                               reinterpret_cast<sockaddr*>(&s), &len);
  if (n < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK) return Receive::kEmpty;
    last_errno_ = errno;
    // An ICMP error from an earlier send is reported once here; the socket is still fine.
    if (errno == ECONNREFUSED || errno == EINTR) return Receive::kEmpty;
    return Receive::kError;
  }
  size = static_cast<std::size_t>(n);
  from = fromSockaddr(s);
  return Receive::kDatagram;
}

bool UdpSocket::waitReadable(std::chrono::microseconds timeout) {
  if (timeout.count() < 0) timeout = std::chrono::microseconds(0);
  pollfd p{fd_, POLLIN, 0};
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(timeout.count() / 1000000);
  ts.tv_nsec = static_cast<long>((timeout.count() % 1000000) * 1000);
  const int rc = ::ppoll(&p, 1, &ts, nullptr);
  if (rc < 0) last_errno_ = errno;
  return rc > 0;
}

}  // namespace remedi::hal
