// A thin non-blocking IPv4 UDP socket over POSIX, shared by the PC-side client and the
// board-side endpoint. Sending and receiving are allocation-free; opening and resolving may
// allocate (error messages) and are never done inside the tick.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace remedi::hal {

/// An IPv4 address and port.
struct UdpAddress {
  std::uint32_t ipv4 = 0;  ///< host byte order (127.0.0.1 = 0x7F000001)
  std::uint16_t port = 0;  ///< host byte order
  bool operator==(const UdpAddress&) const = default;
};
/// "A.B.C.D:PORT".
std::string toString(const UdpAddress& address);

/// Splits "HOST:PORT" (PORT 1..65535; 0 too when allow_zero_port). False with a message
/// "<what>: expected HOST:PORT ..., got '<text>'" otherwise.
bool parseHostPort(std::string_view text, std::string_view what, std::string& host,
                   std::uint16_t& port, std::string& error, bool allow_zero_port = false);
/// Resolves an IPv4 host name or dotted quad ("" = any address, 0.0.0.0).
bool resolveIpv4(const std::string& host, std::uint16_t port, UdpAddress& out, std::string& error);

class UdpSocket {
 public:
  enum class Receive : std::uint8_t {
    kDatagram,  ///< one datagram received (its size may be 0 or above the buffer)
    kEmpty,     ///< nothing pending
    kError,     ///< the socket failed (errno in lastErrno())
  };

  UdpSocket() = default;
  ~UdpSocket() { close(); }
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;
  UdpSocket(UdpSocket&& other) noexcept;
  UdpSocket& operator=(UdpSocket&& other) noexcept;

  /// Opens a non-blocking socket bound to `local` (port 0 = ephemeral).
  bool open(const UdpAddress& local, std::string& error);
  void close();
  bool isOpen() const { return fd_ >= 0; }
  /// The bound address (the port the kernel chose when bound to 0).
  UdpAddress localAddress() const { return local_; }

  /// Sends one datagram without blocking. False when it was not sent (lastErrno()).
  bool sendTo(std::span<const std::uint8_t> bytes, const UdpAddress& to);
  /// Receives one datagram without blocking. `size` is the datagram's real length, even
  /// when it was larger than `buffer` (then only the buffer's worth was copied).
  Receive receiveFrom(std::span<std::uint8_t> buffer, std::size_t& size, UdpAddress& from);
  /// Waits until a datagram is pending or `timeout` has passed (ppoll). False on timeout.
  bool waitReadable(std::chrono::microseconds timeout);

  int lastErrno() const { return last_errno_; }
  /// Asks for a kernel receive buffer of `bytes` (SO_RCVBUFFORCE when permitted, else
  /// SO_RCVBUF, capped by net.core.rmem_max), so that a burst waits for the next tick
  /// instead of being dropped; returns the size granted (the kernel's figure). After open().
  int setReceiveBuffer(int bytes);

 private:
  int fd_ = -1;
  int last_errno_ = 0;
  UdpAddress local_;
};

}  // namespace remedi::hal
