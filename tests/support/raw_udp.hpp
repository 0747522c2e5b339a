// Raw loopback sockets for the board-link attack tests: a forger that sends UDP datagrams
// with any source address and port (an IPv4 raw socket, IP_HDRINCL), and a sniffer that
// records the UDP datagrams sent to a port on the loopback interface (AF_PACKET). Both
// need CAP_NET_RAW; `available()` says whether the kernel allowed them (tests skip
// otherwise, with a warning). Loopback only: every address is 127.0.0.1.
#pragma once

#include <arpa/inet.h>
#include <linux/if_packet.h>
#include <net/ethernet.h>
#include <net/if.h>
#include <netinet/in.h>
#include <netinet/ip.h>
#include <netinet/udp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

namespace remedi::test {

/// Sends UDP datagrams with a forged source port (and 127.0.0.1 as source address).
class RawUdpForger {
 public:
  RawUdpForger() { fd_ = ::socket(AF_INET, SOCK_RAW, IPPROTO_RAW); }
  ~RawUdpForger() {
    if (fd_ >= 0) ::close(fd_);
  }
  RawUdpForger(const RawUdpForger&) = delete;
  RawUdpForger& operator=(const RawUdpForger&) = delete;
  bool available() const { return fd_ >= 0; }

  /// One datagram from 127.0.0.1:`from_port` to 127.0.0.1:`to_port`.
  bool send(std::uint16_t from_port, std::uint16_t to_port, std::span<const std::uint8_t> payload) {
    std::array<std::uint8_t, 2048> packet{};
    const std::size_t total = sizeof(iphdr) + sizeof(udphdr) + payload.size();
    if (total > packet.size()) return false;
    iphdr ip{};
    ip.ihl = 5;
    ip.version = 4;
    ip.ttl = 64;
    ip.protocol = IPPROTO_UDP;
    ip.tot_len = htons(static_cast<std::uint16_t>(total));
    ip.saddr = htonl(INADDR_LOOPBACK);
    ip.daddr = htonl(INADDR_LOOPBACK);
    udphdr udp{};
    udp.source = htons(from_port);
    udp.dest = htons(to_port);
    udp.len = htons(static_cast<std::uint16_t>(sizeof(udphdr) + payload.size()));
    udp.check = 0;  // no UDP checksum (allowed over IPv4); the kernel fills the IP one
    std::memcpy(packet.data(), &ip, sizeof ip);
    std::memcpy(packet.data() + sizeof ip, &udp, sizeof udp);
    std::memcpy(packet.data() + sizeof ip + sizeof udp, payload.data(), payload.size());
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    return ::sendto(fd_, packet.data(), total, 0, reinterpret_cast<const sockaddr*>(&to),
                    sizeof to) == static_cast<ssize_t>(total);
  }

 private:
  int fd_ = -1;
};

/// Records UDP payloads sent to 127.0.0.1:`port` (as seen on the loopback interface).
class LoopbackSniffer {
 public:
  struct Datagram {
    std::uint16_t from_port = 0;
    std::vector<std::uint8_t> payload;
  };

  explicit LoopbackSniffer(std::uint16_t port) : port_(port) {
    fd_ = ::socket(AF_PACKET, SOCK_DGRAM, htons(ETH_P_IP));
    if (fd_ < 0) return;
    sockaddr_ll at{};
    at.sll_family = AF_PACKET;
    at.sll_protocol = htons(ETH_P_IP);
    at.sll_ifindex = static_cast<int>(if_nametoindex("lo"));
    if (at.sll_ifindex == 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&at), sizeof at) != 0) {
      ::close(fd_);
      fd_ = -1;
    }
  }
  ~LoopbackSniffer() {
    if (fd_ >= 0) ::close(fd_);
  }
  LoopbackSniffer(const LoopbackSniffer&) = delete;
  LoopbackSniffer& operator=(const LoopbackSniffer&) = delete;
  bool available() const { return fd_ >= 0; }

  /// Everything captured so far (waits up to `wait` for the first packet).
  std::vector<Datagram> drain(std::chrono::milliseconds wait = std::chrono::milliseconds(0)) {
    std::vector<Datagram> out;
    if (fd_ < 0) return out;
    pollfd p{fd_, POLLIN, 0};
    ::poll(&p, 1, static_cast<int>(wait.count()));
    std::array<std::uint8_t, 4096> buf{};
    for (;;) {
      sockaddr_ll from{};
      socklen_t len = sizeof from;
      const ssize_t n = ::recvfrom(fd_, buf.data(), buf.size(), MSG_DONTWAIT,
                                   reinterpret_cast<sockaddr*>(&from), &len);
      if (n <= 0) break;
      if (from.sll_pkttype == PACKET_OUTGOING) continue;  // each loopback packet shows twice
      if (static_cast<std::size_t>(n) < sizeof(iphdr)) continue;
      iphdr ip{};
      std::memcpy(&ip, buf.data(), sizeof ip);
      const std::size_t ihl = 4u * ip.ihl;
      if (ip.protocol != IPPROTO_UDP || static_cast<std::size_t>(n) < ihl + sizeof(udphdr)) {
        continue;
      }
      udphdr udp{};
      std::memcpy(&udp, buf.data() + ihl, sizeof udp);
      if (ntohs(udp.dest) != port_) continue;
      Datagram d;
      d.from_port = ntohs(udp.source);
      d.payload.assign(buf.begin() + static_cast<std::ptrdiff_t>(ihl + sizeof udp),
                       buf.begin() + n);
      out.push_back(std::move(d));
    }
    return out;
  }

 private:
  int fd_ = -1;
  std::uint16_t port_ = 0;
};

}  // namespace remedi::test
