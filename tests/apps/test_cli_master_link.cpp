// The doctor's station as its own process (issue 17) from the command line: `remedi keygen`
// and the key files every master-link command loads (hal::loadLinkKey), `remedi master`
// against `remedi run --master-listen ... --realtime` over loopback, through `remedi relay`.
// The tests that run on the wall clock are named "master link ..." (the sanitizer run
// excludes them); each is bounded by --set duration= and by timeouts.
#include <signal.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "remedi/hal/udp_socket.hpp"
#include "support/background_remedi.hpp"
#include "support/raw_udp.hpp"
#include "support/run_command.hpp"
#include "support/scenario_cli.hpp"

namespace fs = std::filesystem;
using namespace remedi::test;

namespace {

fs::path tmpDir() {
  return tmpDirOf("remedi_cli_master_link");
}

unsigned modeOf(const fs::path& p) {
  struct stat st {};
  REQUIRE(::stat(p.c_str(), &st) == 0);
  return static_cast<unsigned>(st.st_mode & 0777);
}

}  // namespace

TEST_CASE("keygen: a fresh 32-byte key, mode 600, never overwritten without --force") {
  const fs::path key = tmpDir() / "fresh.key";
  fs::remove(key);
  const CommandResult a = runRemedi("keygen --out " + key.string());
  INFO(a.err);
  REQUIRE(a.status == 0);
  CHECK(modeOf(key) == 0600);
  const std::string first = slurp(key);
  REQUIRE(first.size() == 65);  // 64 hex digits and a newline
  CHECK(first.back() == '\n');
  CHECK(first.find_first_not_of("0123456789abcdef") == 64);

  const CommandResult again = runRemedi("keygen --out " + key.string());
  CHECK(again.status == 2);
  CHECK(again.err.find("exists") != std::string::npos);
  CHECK(slurp(key) == first);  // untouched

  fs::permissions(key, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  const CommandResult forced = runRemedi("keygen --force --out " + key.string());
  REQUIRE(forced.status == 0);
  CHECK(modeOf(key) == 0600);  // the replacement is private again
  CHECK(slurp(key) != first);  // a new key (2^-256 to fail)
}

// ---- the networked runs (wall clock; "master link ..." so the sanitizer run skips them) ----

namespace {

// `remedi ARGS` in the background, its output in tmpDir()/NAME.out and .err.
class Proc : public BackgroundRemedi {
 public:
  Proc(const std::string& name, const std::string& args)
      : BackgroundRemedi(args, tmpDir() / (name + ".out"), tmpDir() / (name + ".err"), NoPort{}) {}
};

nlohmann::json jsonFile(const fs::path& p) {
  const std::string text = slurp(p);
  INFO(p.string() << ": " << text);
  REQUIRE_FALSE(text.empty());
  return nlohmann::json::parse(text);
}

fs::path keyFile(const std::string& name) {
  const fs::path key = tmpDir() / name;
  fs::remove(key);
  REQUIRE(runRemedi("keygen --out " + key.string()).status == 0);
  return key;
}

// The arm's run with the master on the network, in the background.
std::unique_ptr<Proc> startArm(const std::string& name, const std::string& file,
                               const fs::path& key, const std::string& extra, int& port) {
  auto arm = std::make_unique<Proc>(
      name + ".arm", "run " + file + " --master-listen udp://127.0.0.1:0 --key " + key.string() +
                         " --realtime --quiet --no-report --out " +
                         (tmpDir() / (name + ".arm")).string() + " " + extra);
  port = arm->waitFor("master link listening on port ");
  return arm;
}

// Peak to peak of |fc| in [from, until], from log.csv (the log's ground-truth contact force).
double forceP2p(const Log& log, double from, double until) {
  double lo = 1e9, hi = -1e9;
  for (std::size_t r = log.at(from); r <= log.at(until) && r < log.rows(); ++r) {
    const double f = log.norm3(r, "fc");
    lo = std::min(lo, f);
    hi = std::max(hi, f);
  }
  return hi - lo;
}

struct NetRun {
  int arm_status = -1, station_status = -1;
  nlohmann::json arm, station;
  fs::path arm_dir, station_dir;
};

// Arm, relay (when `relay` is not empty: its impairment options) and station, one run.
NetRun runNetworked(const std::string& name, const std::string& file, const std::string& relay,
                    const std::string& arm_extra = "") {
  const fs::path key = keyFile(name + ".key");
  int port = 0;
  auto arm = startArm(name, file, key, arm_extra, port);
  std::unique_ptr<Proc> relay_proc;
  if (!relay.empty()) {
    relay_proc = std::make_unique<Proc>(
        name + ".relay", "relay --listen udp://127.0.0.1:0 --forward udp://127.0.0.1:" +
                             std::to_string(port) + " " + relay);
    port = relay_proc->waitFor("listening on port ");
  }
  NetRun r;
  r.arm_dir = tmpDir() / (name + ".arm");
  r.station_dir = tmpDir() / (name + ".station");
  Proc station(name + ".station",
               "master " + file + " --connect udp://127.0.0.1:" + std::to_string(port) + " --key " +
                   key.string() + " --out " + r.station_dir.string() + " " + arm_extra);
  r.station_status = station.waitExit(120);
  r.arm_status = arm->waitExit(120);
  INFO("arm: " << arm->err() << "\nstation: " << station.err());
  REQUIRE(r.arm_status >= 0);
  REQUIRE(r.station_status >= 0);
  r.arm = jsonFile(r.arm_dir / "summary.json");
  r.station = jsonFile(r.station_dir / "summary.json");
  return r;
}

}  // namespace

TEST_CASE(
    "master link: teleop_delay_wave over the relay matches the in-process channel, and "
    "the direct channel limit-cycles there too") {
  for (const std::string name : {"teleop_delay_wave", "teleop_delay_direct"}) {
    INFO(name);
    const std::string file = scenarioPath(name + ".yaml");
    // The in-process channel: 100 ms each way, up to 5 ms jitter (the scenario's).
    const Log local = runScenarioOk(tmpDir(), file, name + ".inproc", "--no-report");
    // The same latency and jitter from the relay between two processes; the scenario's own
    // channel delay is not applied on the network path (the relay is the network).
    const NetRun net = runNetworked(name, file, "--latency-ms 100 --jitter-ms 5 --seed 1");
    CHECK(net.arm_status == 0);  // the scenario's expectations hold over the network
    CHECK(net.station_status == 0);
    const Log remote = readLog(net.arm_dir / "log.csv");
    const double a0 = forceP2p(local, 5, 8.5), a1 = forceP2p(local, 8.5, 12);
    const double b0 = forceP2p(remote, 5, 8.5), b1 = forceP2p(remote, 8.5, 12);
    INFO("force p2p in-process " << a0 << ", " << a1 << " N; over the relay " << b0 << ", " << b1
                                 << " N");
    // The contact transient (5-8.5 s) depends on when each sample arrives: it matches only when
    // the arm kept its 1 kHz pace. A period stretched by a loaded machine (a page fault, a
    // build beside the tests) lags the arm's clock behind the station's, and the transient
    // differs by up to half of itself (seen: 30 ms, 1.64 against 1.11 N), while the settled
    // contact after it still matches. Then only the regime of the transient is checked (below).
    const double longest_period_s = net.arm["realtime"]["longest_period_s"].get<double>();
    INFO("the arm's longest period " << longest_period_s * 1e3 << " ms");
    if (longest_period_s <= 0.005) {
      CHECK(std::abs(b0 - a0) <= 0.2 * a0);  // measured: within 2 %
    } else {
      WARN("the arm's pace slipped (longest period " << longest_period_s * 1e3
                                                     << " ms): transient not compared");
    }
    CHECK(std::abs(b1 - a1) <= 0.2 * a1);
    if (name == "teleop_delay_direct") {
      CHECK(b0 > 8.0);  // a limit cycle, not a settled contact (wave: about 1 N)
      CHECK(b1 > 8.0);
    } else {
      CHECK(b0 < 3.0);  // settling, not a limit cycle, from the first contact on
      CHECK(b1 < 3.0);
    }
    const auto& ml = net.arm["master_link"];
    INFO(ml.dump());
    CHECK(ml["rejected"]["auth"] == 0);
    CHECK(ml["rejected"]["replay"] == 0);
    CHECK(ml["rejected"]["malformed"] == 0);
    CHECK(ml["rejected"]["foreign"] == 0);
    CHECK(ml["sessions"] == 1);
    CHECK(ml["late"].get<int>() > 1000);  // 5 ms of jitter at 1 kHz reorders a lot
    CHECK(ml["lost"].get<int>() <= 100);  // only those in flight at the end (100 ms)
    // 2 x 100 ms + the jitter (mean 2 x 2.5 ms) + up to a tick of waiting at each end.
    CHECK(ml["rtt_ms"]["p50"].get<double>() > 200.0);
    CHECK(ml["rtt_ms"]["p50"].get<double>() < 212.0);
    CHECK(ml["rtt_ms"]["max"].get<double>() < 400.0);  // the relay is not real-time
    CHECK(net.station["master_link"]["rtt_ms"]["p50"].get<double>() > 200.0);
  }
}

TEST_CASE(
    "master link: a wrong key never couples, the arm does what it does alone, the station "
    "says why") {
  // fig11_direct_misaligned never couples in-process either (90 deg out of sync): the arm's
  // path without a doctor who can couple, the oracle for a station that cannot get in.
  const std::string file = scenarioPath("fig11_direct_misaligned.yaml");
  const Log alone =
      runScenarioOk(tmpDir(), file, "wrong_key.inproc", "--no-report --set duration=3");
  const fs::path arm_key = keyFile("wrong_key.arm.key");
  const fs::path station_key = keyFile("wrong_key.station.key");
  int port = 0;
  auto arm = startArm("wrong_key", file, arm_key, "--set duration=3", port);
  const CommandResult st =
      runRemedi("master " + file + " --connect udp://127.0.0.1:" + std::to_string(port) +
                " --key " + station_key.string() + " --connect-timeout 1 --quiet --out " +
                (tmpDir() / "wrong_key.station").string());
  CHECK(st.status == 1);
  CHECK(st.err.find("authentication failed") != std::string::npos);
  REQUIRE(arm->waitExit(60) >= 0);
  const nlohmann::json s = jsonFile(tmpDir() / "wrong_key.arm" / "summary.json");
  const auto& ml = s["master_link"];
  INFO(ml.dump());
  CHECK(ml["sessions"] == 0);
  CHECK(ml["accepted"] == 0);
  CHECK(ml["rejected"]["auth"].get<int>() > 0);
  CHECK(ml["received"] == ml["rejected"]["auth"]);
  CHECK(s["teleop"]["couplings"] == 0);
  const Log net = readLog(tmpDir() / "wrong_key.arm" / "log.csv");
  REQUIRE(net.rows() == alone.rows());
  double worst = 0.0;
  for (std::size_t r = 0; r < net.rows(); ++r) {
    CHECK(net(r, "coupled") == 0.0);
    worst = std::max(worst, (column3(net, r, "tip") - column3(alone, r, "tip")).norm());
  }
  CHECK(worst < 1e-4);  // < 0.1 mm; measured: bit-identical paths (0)
}

namespace {

struct AttackCounts {
  int replayed = 0, tampered = 0, forged = 0, garbage = 0, truncated = 0, oversized = 0,
      foreign = 0;
  int total() const {
    return replayed + tampered + forged + garbage + truncated + oversized + foreign;
  }
};

// The attacker, in its own process: records the station's genuine datagrams to the arm on
// the loopback interface, then sends 3000 datagrams with the station's source address
// (replays, tampered copies, forgeries, garbage, truncated and oversized ones) and 500
// genuine copies from its own port. Writes what it sent to `result` and exits.
[[noreturn]] void attacker(std::uint16_t arm_port, const fs::path& result) {
  std::vector<std::vector<std::uint8_t>> captured;
  std::uint16_t station_port = 0;
  {
    LoopbackSniffer sniffer(arm_port);
    // Bounded by the wall clock, not by a count of polls: on a loaded machine the station
    // may take seconds to start, and other traffic to the port ends polls early.
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (captured.size() < 200 && std::chrono::steady_clock::now() < give_up) {
      for (auto& d : sniffer.drain(std::chrono::milliseconds(10))) {
        if (d.payload.size() == 176) {  // master samples (the session is up)
          station_port = d.from_port;
          captured.push_back(d.payload);
        }
      }
    }
  }
  if (captured.size() < 200) {
    std::fprintf(stderr, "attacker: captured %zu master samples in 60 s, wanted 200\n",
                 captured.size());
    ::_exit(3);
  }
  RawUdpForger forger;
  remedi::hal::UdpSocket own;
  std::string error;
  if (!forger.available() || !own.open(remedi::hal::UdpAddress{0x7F000001u, 0}, error)) ::_exit(4);
  AttackCounts c;
  std::uint64_t x = 0x9E3779B97F4A7C15ull;
  auto rnd = [&x] {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    return x;
  };
  const remedi::hal::UdpAddress arm{0x7F000001u, arm_port};
  for (int i = 0; i < 3000; ++i) {
    std::vector<std::uint8_t> d = captured[rnd() % captured.size()];
    bool spoof = true;
    switch (i % 6) {
      case 0:  // replayed: an exact copy of an accepted datagram
        ++c.replayed;
        break;
      case 1:  // tampered: one flipped bit in the ciphertext or tag
        d[24 + rnd() % 152] ^= static_cast<std::uint8_t>(1u << (rnd() % 8));
        ++c.tampered;
        break;
      case 2:  // forged: a valid header of the live session, made-up sealed bytes
        for (std::size_t k = 16; k < d.size(); ++k) d[k] = static_cast<std::uint8_t>(rnd());
        ++c.forged;
        break;
      case 3:  // garbage, truncated or oversized in turn
        if ((i / 6) % 3 == 0) {
          d.resize(1 + rnd() % 300);
          for (auto& b : d) b = static_cast<std::uint8_t>(rnd());
          ++c.garbage;
        } else if ((i / 6) % 3 == 1) {
          d.resize(rnd() % 176);
          ++c.truncated;
        } else {
          d.resize(177 + rnd() % 1000, 0x5A);
          ++c.oversized;
        }
        break;
      case 4:  // a genuine copy, but from another address: foreign
        spoof = false;
        ++c.foreign;
        break;
      default:  // replayed again (copies of old ones: duplicate or older than the window)
        ++c.replayed;
        break;
    }
    if (spoof) {
      forger.send(station_port, arm_port, d);
    } else {
      own.sendTo(d, arm);
    }
    std::this_thread::sleep_for(std::chrono::microseconds(1500));
  }
  std::ofstream(result) << nlohmann::json{{"replayed", c.replayed},   {"tampered", c.tampered},
                                          {"forged", c.forged},       {"garbage", c.garbage},
                                          {"truncated", c.truncated}, {"oversized", c.oversized},
                                          {"foreign", c.foreign},     {"total", c.total()}}
                               .dump();
  ::_exit(0);
}

}  // namespace

TEST_CASE(
    "master link: an attacker's 3000 datagrams during a coupled run are all rejected and "
    "counted, and nothing of them reaches the arm") {
  if (!RawUdpForger().available() || !LoopbackSniffer(1).available()) {
    WARN("no raw sockets (needs CAP_NET_RAW): the attacker test is skipped");
    return;
  }
  const std::string file = scenarioPath("teleop_delay_wave.yaml");
  const fs::path key = keyFile("attack.key");
  int port = 0;
  auto arm = startArm("attack", file, key, "", port);
  const fs::path result = tmpDir() / "attack.result.json";
  fs::remove(result);
  const pid_t attack = ::fork();
  REQUIRE(attack >= 0);
  if (attack == 0) attacker(static_cast<std::uint16_t>(port), result);
  const fs::path station_dir = tmpDir() / "attack.station";
  Proc station("attack.station", "master " + file +
                                     " --connect udp://127.0.0.1:" + std::to_string(port) +
                                     " --key " + key.string() + " --out " + station_dir.string());
  const int station_status = station.waitExit(120);
  const int arm_status = arm->waitExit(120);
  int st = 0;
  ::waitpid(attack, &st, 0);
  INFO("arm: " << arm->err() << "\nstation: " << station.err());
  REQUIRE(WIFEXITED(st));
  REQUIRE(WEXITSTATUS(st) == 0);
  CHECK(station_status == 0);
  CHECK(arm_status == 0);  // the examination still passes its expectations
  const nlohmann::json sent = jsonFile(result);
  const nlohmann::json s = jsonFile(tmpDir() / "attack.arm" / "summary.json");
  const nlohmann::json ss = jsonFile(station_dir / "summary.json");
  const auto& ml = s["master_link"];
  INFO("attacker: " << sent.dump() << "\narm: " << ml.dump());
  CHECK(sent["total"] == 3000);
  // Every datagram accounted for, each under its reason.
  CHECK(ml["rejected"]["replay"] == sent["replayed"]);
  CHECK(ml["rejected"]["auth"].get<int>() ==
        sent["tampered"].get<int>() + sent["forged"].get<int>());
  CHECK(ml["rejected"]["malformed"].get<int>() ==
        sent["garbage"].get<int>() + sent["truncated"].get<int>() + sent["oversized"].get<int>());
  CHECK(ml["rejected"]["foreign"] == sent["foreign"]);
  const auto received = ml["received"].get<std::uint64_t>();
  const auto accepted = ml["accepted"].get<std::uint64_t>();
  CHECK(received == accepted + 3000 + ml["ignored"].get<std::uint64_t>());
  const auto station_sent = ss["master_link"]["sent"].get<std::uint64_t>();
  CHECK(accepted <= station_sent);
  CHECK(accepted + 100 >= station_sent);  // only the station's last ones after the arm's end
  CHECK(s["teleop"]["couplings"] == 1);
  // Nothing the PC used came from the attacker: every x_m the arm logged is one the station
  // logged sending within 0.3 s (the two clocks agree to a few ticks; a skipped
  // period at the arm is caught up within a block of 100 ticks).
  const Log a = readLog(tmpDir() / "attack.arm" / "log.csv");
  // The station's log (numbers only): t and x_m, in time order.
  std::vector<double> mt;
  std::vector<Eigen::Vector3d> mx;
  {
    std::ifstream in(station_dir / "log.csv");
    std::string line;
    std::getline(in, line);
    const auto head = splitComma(line);
    const auto col = [&head](const std::string& name) {
      return static_cast<std::size_t>(std::find(head.begin(), head.end(), name) - head.begin());
    };
    const std::size_t ct = col("t"), cx = col("x_m_x");
    REQUIRE(cx + 2 < head.size());
    while (std::getline(in, line)) {
      const auto c = splitComma(line);
      mt.push_back(std::stod(c[ct]));
      mx.emplace_back(std::stod(c[cx]), std::stod(c[cx + 1]), std::stod(c[cx + 2]));
    }
  }
  REQUIRE(mt.size() > 1000);
  std::size_t unmatched = 0, checked = 0;
  for (std::size_t r = 0; r < a.rows(); ++r) {
    const double t = a(r, "t");
    if (t < mt.front()) continue;
    const Eigen::Vector3d xm = column3(a, r, "xm");
    bool found = false;
    for (auto q =
             static_cast<std::size_t>(std::lower_bound(mt.begin(), mt.end(), t - 0.3) - mt.begin());
         q < mt.size() && mt[q] <= t + 0.3 && !found; ++q) {
      found = (mx[q] - xm).norm() < 1e-7;
    }
    unmatched += !found;
    ++checked;
  }
  CHECK(checked > 10000);
  CHECK(unmatched == 0);
}

TEST_CASE(
    "master link: a station that dies while coupled trips the master-silent watchdog as "
    "in-process (master_silent 300 ticks after its last sample, then Failure, brakes on)") {
  const std::string file = scenarioPath("fig11_direct_aligned.yaml");  // coupled from 1 s
  const fs::path key = keyFile("silent.key");
  int port = 0;
  auto arm = startArm("silent", file, key, "--set duration=3", port);
  const fs::path station_dir = tmpDir() / "silent.station";
  auto station = std::make_unique<Proc>(
      "silent.station", "master " + file + " --connect udp://127.0.0.1:" + std::to_string(port) +
                            " --key " + key.string() + " --out " + station_dir.string() +
                            " --set duration=3");
  station->waitFor("session up at t = ");
  std::this_thread::sleep_for(std::chrono::milliseconds(1700));  // coupled by now
  const std::string err = station->err();
  station.reset();  // SIGTERM: its bye ends the session; from then on nothing arrives
  REQUIRE(arm->waitExit(60) >= 0);
  INFO("station: " << err << "\narm: " << arm->err());
  const Log a = readLog(tmpDir() / "silent.arm" / "log.csv");
  // The station's last sample: the last row it logged (its clock is the arm's).
  double t_last = 0.0;
  {
    std::ifstream in(station_dir / "log.csv");
    std::string line, last;
    std::getline(in, line);
    while (std::getline(in, line)) last = line;
    REQUIRE_FALSE(last.empty());
    t_last = std::stod(splitComma(last)[0]);
  }
  const std::size_t press = a.first(0, [&](std::size_t r) { return a(r, "coupled") > 0.5; });
  REQUIRE(press < a.rows());
  const std::size_t fault = a.first(
      0, [&](std::size_t r) { return a.fault[r].find("master_silent") != std::string::npos; });
  REQUIRE(fault < a.rows());
  CHECK(a(fault, "t") > a(press, "t"));
  const double latency = a(fault, "t") - t_last;
  INFO("last sample " << t_last << " s, master_silent at " << a(fault, "t") << " s");
  CHECK(latency >= 0.300 - 0.003);  // master_timeout_ticks = 300, one-way ~0.1 ms + a tick
  CHECK(latency <= 0.300 + 0.010);
  const std::size_t failure =
      a.first(fault, [&](std::size_t r) { return a.state[r] == "Failure"; });
  REQUIRE(failure < a.rows());
  CHECK(failure - fault <= 1);  // as teleop_link_loss.yaml requires in-process
  const std::size_t brakes = a.first(fault, [&](std::size_t r) { return a(r, "brakes") > 0.5; });
  CHECK(brakes - fault <= 2);
  const nlohmann::json s = jsonFile(tmpDir() / "silent.arm" / "summary.json");
  CHECK(s["master_link"]["watchdog_trips"] == 1);
}

TEST_CASE(
    "master link: a station killed while coupled, then restarted: the arm latches Failure "
    "(master_silent), the new station gets a new session and does not move the arm") {
  // fig11_incremental couples at 1 s and moves the hand 30 cm up from 1.5 s to 3 s: the
  // second station's samples move a lot while the arm is failed.
  const std::string file = scenarioPath("fig11_incremental.yaml");
  const fs::path key = keyFile("restart.key");
  int port = 0;
  auto arm = startArm("restart", file, key, "--set duration=4", port);
  const std::string connect = " --connect udp://127.0.0.1:" + std::to_string(port) + " --key " +
                              key.string() + " --set duration=4 --out ";
  auto first = std::make_unique<Proc>(
      "restart.station1", "master " + file + connect + (tmpDir() / "restart.station1").string());
  first->waitFor("session up at t = ");
  std::this_thread::sleep_for(std::chrono::milliseconds(1300));  // coupled
  first->kill(SIGKILL);  // no bye: the arm's session just goes silent
  const std::string first_err = first->err();
  first.reset();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const fs::path second_dir = tmpDir() / "restart.station2";
  Proc second("restart.station2", "master " + file + connect + second_dir.string());
  second.waitFor("session up at t = ");
  REQUIRE(arm->waitExit(30) >= 0);
  REQUIRE(second.waitExit(30) >= 0);
  INFO("station 1: " << first_err << "\nstation 2: " << second.err() << "\narm: " << arm->err());
  const Log a = readLog(tmpDir() / "restart.arm" / "log.csv");
  const std::size_t press = a.first(0, [&](std::size_t r) { return a(r, "coupled") > 0.5; });
  REQUIRE(press < a.rows());
  const std::size_t fault = a.first(
      0, [&](std::size_t r) { return a.fault[r].find("master_silent") != std::string::npos; });
  REQUIRE(fault < a.rows());
  CHECK(a(fault, "t") > a(press, "t"));
  // Failure latches (docs/decision-maker.md row 27: only RESET leaves it): to the end, never
  // coupled again, whatever the new station sends.
  const std::size_t failure =
      a.first(fault, [&](std::size_t r) { return a.state[r] == "Failure"; });
  REQUIRE(failure < a.rows());
  CHECK(failure - fault <= 1);
  std::size_t not_failed = 0, coupled = 0;
  for (std::size_t r = failure; r < a.rows(); ++r) {
    not_failed += a.state[r] != "Failure";
    coupled += r > failure && a(r, "coupled") > 0.5;  // the Failure's own row still shows it
  }
  CHECK(not_failed == 0);
  CHECK(coupled == 0);
  // The second station's session: its samples reached the arm (x_m as the PC logs it moves
  // with its hand), the tip does not follow them. From 0.2 s after the Failure (the brakes
  // hold; the stop's jolt is over) to the end.
  const std::size_t from = a.at(a(failure, "t") + 0.2);
  REQUIRE(from + 1000 < a.rows());
  const Eigen::Vector3d tip0 = column3(a, from, "tip"), xm0 = column3(a, from, "xm");
  double tip_moved = 0.0, xm_moved = 0.0;
  for (std::size_t r = from; r < a.rows(); ++r) {
    tip_moved = std::max(tip_moved, (column3(a, r, "tip") - tip0).norm());
    xm_moved = std::max(xm_moved, (column3(a, r, "xm") - xm0).norm());
  }
  INFO("after the Failure: x_m moved " << 1e3 * xm_moved << " mm, the tip " << 1e3 * tip_moved
                                       << " mm");
  CHECK(xm_moved > 0.05);   // the new station's hand: up to 3 s
  CHECK(tip_moved < 1e-4);  // < 0.1 mm
  const nlohmann::json s = jsonFile(tmpDir() / "restart.arm" / "summary.json");
  const auto& ml = s["master_link"];
  INFO(ml.dump());
  CHECK(ml["sessions"] == 2);  // the restarted station got a new session, not the stale one
  CHECK(ml["watchdog_trips"] == 1);
  CHECK(ml["rejected"]["auth"] == 0);
  CHECK(ml["rejected"]["malformed"] == 0);
  CHECK(s["teleop"]["couplings"] == 1);
  const nlohmann::json s2 = jsonFile(second_dir / "summary.json");
  INFO(s2["master_link"].dump());
  CHECK(s2["master_link"]["sessions"] == 1);
  CHECK(s2["master_link"]["accepted"].get<int>() > 1000);  // the arm kept answering it
}
