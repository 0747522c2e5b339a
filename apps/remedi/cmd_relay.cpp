// remedi relay --listen udp://HOST:PORT --forward udp://HOST:PORT [impairments]: a UDP
// forwarder that puts a real network's impairments between two processes (issue 17), since
// the machines the twin runs on may have no netem qdisc. Datagrams that arrive on --listen
// go to --forward from the relay's own socket ("forward": station -> arm); the answers to
// that socket go back to the last sender on --listen ("back"). Per direction, seeded:
// latency + uniform jitter, Bernoulli loss, duplication (a second copy with its own delay)
// and reordering (a datagram held back an extra 1-5 ms so that later ones overtake it). A
// value "A" applies to both directions, "A,B" is forward,back. The draws come from one
// std::mt19937_64 per direction mapped to [0, 1) with 53 bits, as sim/network.cpp does: the
// same seed gives the same fates on every platform. Prints its figures as JSON when it ends
// (SIGINT/SIGTERM or --duration), also to --stats FILE.

#include <algorithm>
#include <array>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <vector>

#include "commands.hpp"
#include "remedi/hal/master_link.hpp"
#include "remedi/hal/udp_socket.hpp"
#include "remedi/scenarios/yaml_util.hpp"

namespace remedi::app {
namespace {

struct RelayCliOptions {
  std::string listen, forward;
  std::string latency_ms = "0", jitter_ms = "0", loss = "0", dup = "0", reorder = "0";
  std::uint64_t seed = 1;
  double duration_s = 0.0;  // 0: until a signal
  std::string stats;
};

struct Impairment {
  double latency_s = 0.0, jitter_s = 0.0, loss = 0.0, dup = 0.0, reorder = 0.0;
};

struct DirectionStats {
  std::uint64_t received = 0, forwarded = 0, lost = 0, duplicated = 0, reordered = 0, overflow = 0,
                send_failures = 0;
};

std::atomic<bool> g_stop_relay{false};
extern "C" void onRelaySignal(int) {
  g_stop_relay.store(true);
}

// "A" or "A,B" into forward and back values in [lo, hi]; throws InputError.
void parsePair(const std::string& text, const std::string& what, double lo, double hi, double scale,
               double& fwd, double& back) {
  std::stringstream ss(text);
  std::string a, b;
  std::getline(ss, a, ',');
  const bool two = static_cast<bool>(std::getline(ss, b, ','));
  auto num = [&](const std::string& s) {
    try {
      std::size_t used = 0;
      const double v = std::stod(s, &used);
      if (used != s.size() || !(v >= lo && v <= hi)) throw std::invalid_argument(s);
      return v * scale;
    } catch (const std::exception&) {
      throw scenarios::InputError(what + ": expected a number in [" + std::to_string(lo) + ", " +
                                  std::to_string(hi) +
                                  "] or two of them, A,B (forward,back), got '" + text + "'");
    }
  };
  fwd = num(a);
  back = two ? num(b) : fwd;
}

double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

struct Pending {
  std::int64_t due_ns = 0;
  std::uint64_t order = 0;  // ties keep arrival order
  int dir = 0;              // 0 forward, 1 back
  std::uint16_t size = 0;
  std::array<std::uint8_t, 1536> bytes{};
};

int runRelay(const RelayCliOptions& opt) {
  hal::UdpAddress listen, forward;
  std::string error;
  if (!hal::mlink::parseUdpUrl(opt.listen, "--listen", listen, error, true) ||
      !hal::mlink::parseUdpUrl(opt.forward, "--forward", forward, error)) {
    throw scenarios::InputError(error);
  }
  std::array<Impairment, 2> imp;
  parsePair(opt.latency_ms, "--latency-ms", 0, 10000, 1e-3, imp[0].latency_s, imp[1].latency_s);
  parsePair(opt.jitter_ms, "--jitter-ms", 0, 10000, 1e-3, imp[0].jitter_s, imp[1].jitter_s);
  parsePair(opt.loss, "--loss", 0, 1, 1, imp[0].loss, imp[1].loss);
  parsePair(opt.dup, "--dup", 0, 1, 1, imp[0].dup, imp[1].dup);
  parsePair(opt.reorder, "--reorder", 0, 1, 1, imp[0].reorder, imp[1].reorder);

  hal::UdpSocket in, out;  // in: the station's side; out: towards the arm
  if (!in.open(listen, error)) throw scenarios::InputError("--listen " + opt.listen + ": " + error);
  if (!out.open(hal::UdpAddress{0, 0}, error)) throw scenarios::InputError("relay: " + error);
  in.setReceiveBuffer(4 << 20);
  out.setReceiveBuffer(4 << 20);
  std::cerr << "remedi relay: listening on port " << in.localAddress().port << "\n";

  std::array<std::mt19937_64, 2> rng{std::mt19937_64(opt.seed), std::mt19937_64(opt.seed + 1)};
  std::array<DirectionStats, 2> st;
  constexpr std::size_t kCapacity = 1 << 14;
  std::vector<std::unique_ptr<Pending>> pool;
  std::vector<Pending*> free_list, queue;  // queue: a min-heap on (due, order)
  pool.reserve(kCapacity);
  for (std::size_t i = 0; i < kCapacity; ++i) {
    pool.push_back(std::make_unique<Pending>());
    free_list.push_back(pool.back().get());
  }
  queue.reserve(kCapacity);
  auto later = [](const Pending* a, const Pending* b) {
    return a->due_ns != b->due_ns ? a->due_ns > b->due_ns : a->order > b->order;
  };
  std::uint64_t order = 0;
  hal::UdpAddress client{};
  bool have_client = false;

  auto schedule = [&](int dir, const std::uint8_t* bytes, std::size_t size, std::int64_t now,
                      bool extra_hold) {
    if (free_list.empty()) {
      ++st[static_cast<std::size_t>(dir)].overflow;
      return;
    }
    const Impairment& m = imp[static_cast<std::size_t>(dir)];
    Pending* p = free_list.back();
    free_list.pop_back();
    const double j = uniform01(rng[static_cast<std::size_t>(dir)]);
    double delay = m.latency_s + m.jitter_s * j;
    if (extra_hold) delay += 1e-3 + 4e-3 * uniform01(rng[static_cast<std::size_t>(dir)]);
    p->due_ns = now + static_cast<std::int64_t>(delay * 1e9);
    p->order = order++;
    p->dir = dir;
    p->size = static_cast<std::uint16_t>(size);
    std::copy(bytes, bytes + size, p->bytes.begin());
    queue.push_back(p);
    std::push_heap(queue.begin(), queue.end(), later);
  };

  auto onArrival = [&](int dir, const std::uint8_t* bytes, std::size_t size, std::int64_t now) {
    DirectionStats& s = st[static_cast<std::size_t>(dir)];
    const Impairment& m = imp[static_cast<std::size_t>(dir)];
    std::mt19937_64& r = rng[static_cast<std::size_t>(dir)];
    ++s.received;
    // Always the same draws per datagram (loss, dup, reorder), whatever the outcome.
    const bool lost = uniform01(r) < m.loss;
    const bool dup = uniform01(r) < m.dup;
    const bool reorder = uniform01(r) < m.reorder;
    if (lost) {
      ++s.lost;
      return;
    }
    if (reorder) ++s.reordered;
    schedule(dir, bytes, size, now, reorder);
    if (dup) {
      ++s.duplicated;
      schedule(dir, bytes, size, now, false);
    }
  };

  auto* old_int = std::signal(SIGINT, onRelaySignal);
  auto* old_term = std::signal(SIGTERM, onRelaySignal);
  const std::int64_t start = hal::mlink::nowNs();
  std::array<std::uint8_t, 1536> buf{};
  while (!g_stop_relay.load()) {
    const std::int64_t now0 = hal::mlink::nowNs();
    if (opt.duration_s > 0 && now0 - start > static_cast<std::int64_t>(opt.duration_s * 1e9)) break;
    // Send what is due.
    while (!queue.empty() && queue.front()->due_ns <= now0) {
      std::pop_heap(queue.begin(), queue.end(), later);
      Pending* p = queue.back();
      queue.pop_back();
      const std::span<const std::uint8_t> bytes(p->bytes.data(), p->size);
      bool ok = true;
      if (p->dir == 0) {
        ok = out.sendTo(bytes, forward);
      } else if (have_client) {
        ok = in.sendTo(bytes, client);
      }
      ++(ok ? st[static_cast<std::size_t>(p->dir)].forwarded
            : st[static_cast<std::size_t>(p->dir)].send_failures);
      free_list.push_back(p);
    }
    // Wait for the station's next datagram, the next one due, or 100 us (the arm's side is
    // looked at after every wait: its datagrams wait at most that long).
    std::int64_t wait_ns = 100000;
    if (!queue.empty()) {
      wait_ns = std::min(wait_ns, std::max<std::int64_t>(0, queue.front()->due_ns - now0));
    }
    if (wait_ns > 0) in.waitReadable(std::chrono::microseconds((wait_ns + 999) / 1000));
    for (int side = 0; side < 2; ++side) {
      hal::UdpSocket& s = side == 0 ? in : out;
      for (int i = 0; i < 256; ++i) {
        std::size_t size = 0;
        hal::UdpAddress from;
        if (s.receiveFrom(buf, size, from) != hal::UdpSocket::Receive::kDatagram) break;
        if (size > buf.size()) size = buf.size();
        const std::int64_t now = hal::mlink::nowNs();
        if (side == 0) {
          client = from;
          have_client = true;
          onArrival(0, buf.data(), size, now);
        } else if (from == forward) {
          onArrival(1, buf.data(), size, now);
        }
      }
    }
  }
  std::signal(SIGINT, old_int);
  std::signal(SIGTERM, old_term);
  auto dirJson = [&](int d) {
    const DirectionStats& s = st[static_cast<std::size_t>(d)];
    const Impairment& m = imp[static_cast<std::size_t>(d)];
    return nlohmann::json{{"latency_ms", 1e3 * m.latency_s},
                          {"jitter_ms", 1e3 * m.jitter_s},
                          {"loss", m.loss},
                          {"dup", m.dup},
                          {"reorder", m.reorder},
                          {"received", s.received},
                          {"forwarded", s.forwarded},
                          {"lost", s.lost},
                          {"duplicated", s.duplicated},
                          {"reordered", s.reordered},
                          {"overflow", s.overflow},
                          {"send_failures", s.send_failures}};
  };
  const nlohmann::json j = {{"seed", opt.seed}, {"forward", dirJson(0)}, {"back", dirJson(1)}};
  std::cout << j.dump(2) << "\n";
  if (!opt.stats.empty()) std::ofstream(opt.stats) << j.dump(2) << "\n";
  return kExitOk;
}

}  // namespace

void addRelayCommand(CLI::App& app, const GlobalOptions& /*global*/, Runner& selected) {
  auto opt = std::make_shared<RelayCliOptions>();
  auto* cmd = app.add_subcommand(
      "relay",
      "a UDP forwarder with seeded latency, jitter, loss, duplication and reordering "
      "per direction, to put between `remedi master` and `remedi run --master-listen`");
  cmd->add_option("--listen", opt->listen, "where the station sends: udp://HOST:PORT (port 0: any)")
      ->required();
  cmd->add_option("--forward", opt->forward, "the arm's --master-listen: udp://HOST:PORT")
      ->required();
  cmd->add_option("--latency-ms", opt->latency_ms, "one-way latency [ms]: A or A,B (forward,back)")
      ->capture_default_str();
  cmd->add_option("--jitter-ms", opt->jitter_ms, "extra delay, uniform in [0, J] [ms]: A or A,B")
      ->capture_default_str();
  cmd->add_option("--loss", opt->loss, "probability a datagram is lost: A or A,B")
      ->capture_default_str();
  cmd->add_option("--dup", opt->dup, "probability a datagram is duplicated: A or A,B")
      ->capture_default_str();
  cmd->add_option("--reorder", opt->reorder,
                  "probability a datagram is held back 1-5 ms (later ones overtake it): A or A,B")
      ->capture_default_str();
  cmd->add_option("--seed", opt->seed, "seed of the impairments")->capture_default_str();
  cmd->add_option("--duration", opt->duration_s, "end after this long [s] (0: at SIGINT/SIGTERM)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 86400.0));
  cmd->add_option("--stats", opt->stats, "also write the figures (JSON) to this file");
  cmd->callback([&selected, opt] { selected = [opt]() -> int { return runRelay(*opt); }; });
}

}  // namespace remedi::app
