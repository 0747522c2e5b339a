// `remedi shadow`'s loop and outputs (docs/shadow.md): the model from a scenario file, the
// mirror's datagrams from a UDP socket, DIR/residuals.csv (one row per mirrored tick) and
// DIR/shadow.json (alarms, resyncs, counts, thresholds), written when the run's end marker
// arrives, on a stop request (SIGINT/SIGTERM), or after --duration.
#pragma once

#include <atomic>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "remedi/hal/udp_socket.hpp"
#include "remedi/scenarios/scenario.hpp"
#include "remedi/shadow/shadow.hpp"

namespace remedi::shadow {

/// The shadow's model from a scenario: its scene and hardware parameters, and the hand-lead
/// periods of its RCCS commands. Never its `world` events.
ShadowConfig configFromScenario(const scenarios::Scenario& sc);

/// residuals.csv, buffered whole rows.
class ResidualsCsv {
 public:
  ~ResidualsCsv();
  bool open(const std::string& path, std::string& error);
  void write(const Residuals& r);
  bool close();  ///< flushes; false when something could not be written
  static std::string header();

 private:
  std::FILE* f_ = nullptr;
  std::vector<char> buffer_;  // stdio's buffer: whole rows
  bool failed_ = false;
};

struct ShadowRunOptions {
  hal::UdpAddress listen;
  std::string out_dir;
  double duration_s = 0.0;  ///< 0: until the end marker or a stop request (wall time)
  /// Discards the tick datagrams whose tick number modulo 1000 is below drop * 1000 (a
  /// deterministic burst of lost datagrams every second, for tests of resynchronisation).
  double drop = 0.0;
  /// Ends the shadow when no datagram arrived for this long after the first tick [s] (the
  /// run is over and its end marker was lost); 0: never.
  double idle_s = 3.0;
  /// Test option: ignores the tick datagrams of the run's first `late_s` seconds, as a
  /// shadow started that late would (it then resynchronises: "late_start").
  double late_s = 0.0;
  const std::atomic<bool>* stop = nullptr;
  std::function<void(std::uint16_t)> on_listening;  ///< the bound port
  std::string scenario_path;                        ///< for shadow.json
};

struct ShadowRunResult {
  bool listening = false;  ///< the socket was bound (else `error` says why)
  bool ended = false;      ///< the end marker arrived
  bool stopped = false, timed_out = false, idle = false;
  std::uint64_t overflow = 0;  ///< datagrams lost because the queue was full
  int receive_buffer = 0;      ///< the socket's receive buffer, as the kernel granted [bytes]
  std::uint64_t datagrams = 0, invalid = 0, dropped = 0, before_start = 0;
  std::string error;  ///< socket or output failure
};

/// Listens, runs the shadow, writes the outputs. Throws nothing after the socket is open.
ShadowRunResult runShadow(Shadow& shadow, const ShadowRunOptions& options);

/// shadow.json's text.
std::string shadowJson(const Shadow& shadow, const ShadowRunResult& result,
                       const ShadowRunOptions& options);

}  // namespace remedi::shadow
