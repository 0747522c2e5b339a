// The board link under attack, on loopback (127.0.0.1 only), as issue 15 found it: the
// board (firmware twin) must refuse commands outside the joint limits; a session must not
// be taken over by a link start, by datagrams with a forged source address, or by a
// recorded command replayed after a re-link; the PC must not take a forged state for the
// board's. The attacker is blind (it does not read the traffic) unless a test says it
// records it. Forging and recording need raw sockets (CAP_NET_RAW): without them those
// tests warn and pass vacuously.
#include <catch2/catch.hpp>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <optional>
#include <random>
#include <thread>

#include "remedi/hal/udp_joints_controller.hpp"
#include "remedi/hal/wire.hpp"
#include "remedi/scenarios/arm_params_yaml.hpp"
#include "remedi/scenarios/params_yaml.hpp"
#include "remedi/scenarios/yaml_util.hpp"
#include "remedi/sim/board_emulator.hpp"
#include "remedi/sim/tissue.hpp"
#include "support/mujoco_fixture.hpp"
#include "support/raw_udp.hpp"
#include "support/sim_board.hpp"

using namespace remedi;
using hal::HalStatus;

namespace {

struct Board : test::SimBoard {
  Board() : SimBoard(7) {}
};

void storePort(std::uint16_t port, void* user) {
  static_cast<std::atomic<int>*>(user)->store(port);
}

struct EmulatorThread {
  Board emulated;
  std::atomic<bool> stop{false};
  std::atomic<int> port{0};
  sim::EmulatorReport report;
  std::thread thread;
  explicit EmulatorThread(bool lockstep, double hold_ms = 10, double brake_ms = 100,
                          const hal::LinkKey* key = nullptr) {
    sim::EmulatorOptions o;
    o.endpoint.listen_host = "127.0.0.1";
    if (key != nullptr) o.endpoint.key = *key;
    o.lockstep = lockstep;
    o.hold_after_ms = hold_ms;
    o.brake_after_ms = brake_ms;
    o.stop = &stop;
    o.duration_s = 20.0;  // a bound, whatever happens
    o.on_listening = storePort;
    o.user = &port;
    thread = std::thread([this, o] {
      sim::BoardEmulator emulator(emulated.board, o);
      report = emulator.run();
    });
    for (int k = 0; k < 2000 && port.load() == 0; ++k) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    REQUIRE(port.load() != 0);
  }
  std::uint16_t boardPort() const { return static_cast<std::uint16_t>(port.load()); }
  void join() {
    stop = true;
    if (thread.joinable()) thread.join();
  }
  ~EmulatorThread() { join(); }
};

hal::UdpJointsControllerConfig pcConfig(std::uint16_t board_port, bool lockstep,
                                        const hal::LinkKey* key = nullptr) {
  hal::UdpJointsControllerConfig c;
  c.board_port = board_port;
  if (key != nullptr) c.key = *key;
  c.local_host = "127.0.0.1";
  if (lockstep) c.lockstep_timeout_ms = 2000;
  c.state_timeout_ms = 1000;
  return c;
}

// A Track command at q with the sequence the PC side uses.
hal::JointsCommand track(const Vector7d& q, std::uint32_t sequence) {
  hal::JointsCommand c;
  c.sequence = sequence;
  c.c_js = JointSpaceCommand::kTrack;
  c.q_sd = q;
  return c;
}

bool rawSocketsAllowed() {
  test::RawUdpForger forger;
  test::LoopbackSniffer sniffer(1);
  if (forger.available() && sniffer.available()) return true;
  WARN("raw sockets not permitted (CAP_NET_RAW): the forging/recording attack is not run");
  return false;
}

}  // namespace

TEST_CASE_METHOD(test::MujocoTest,
                 "Board limits: a command outside the joint limits is refused and stops the arm") {
  Board b;
  REQUIRE(b.board.configure() == HalStatus::kOk);
  REQUIRE(b.board.activate() == HalStatus::kOk);
  hal::JointsState s;
  REQUIRE(b.board.read(s) == HalStatus::kOk);
  std::uint32_t seq = 0;
  // Tracking where the arm is, for a while: a good command, applied.
  for (int k = 0; k < 50; ++k) {
    REQUIRE(b.board.write(track(b.q_init, ++seq)) == HalStatus::kOk);
    REQUIRE(b.board.read(s) == HalStatus::kOk);
  }
  REQUIRE(s.allEnabled());
  const Vector7d q_before = b.plant.q();

  hal::JointsCommand bad = track(b.q_init, ++seq);
  const double v_limit = b.model.limits()[1].velocity;  // joint 2 [rad/s]
  SECTION("q_sd = 1e300 rad") {
    bad.q_sd[1] = 1e300;
  }
  SECTION("q_sd past the joint's upper limit") {
    bad.q_sd[1] = b.model.limits()[1].upper + 0.01;
  }
  SECTION("a velocity feed-forward above the joint's limit") {
    bad.dq_ff[1] = 2.0 * v_limit;
  }
  SECTION("a step of q_sd larger than the velocity limit allows in one period") {
    bad.q_sd[1] += 3.0 * v_limit * 0.001;
  }
  REQUIRE(b.board.write(bad) == HalStatus::kOk);
  REQUIRE(b.board.read(s) == HalStatus::kOk);
  // The board refused it: no torque, drives off, brakes on, joint 2 reports a fault.
  CHECK(s.tau_d.isZero());
  CHECK_FALSE(s.allEnabled());
  CHECK(s.anyBrakeEngaged());
  CHECK((s.joint_flags[1] & joint_flags::kFaultDrive) != 0);
  // And it stays stopped: a later good command is not obeyed until the fault is cleared.
  for (int k = 0; k < 20; ++k) {
    REQUIRE(b.board.write(track(b.q_init, ++seq)) == HalStatus::kOk);
    REQUIRE(b.board.read(s) == HalStatus::kOk);
  }
  CHECK_FALSE(s.allEnabled());
  CHECK((b.plant.q() - q_before).cwiseAbs().maxCoeff() < 0.005);  // [rad]
}

TEST_CASE_METHOD(test::MujocoTest, "Board limits: a moving reference within the limits is obeyed") {
  Board b;
  REQUIRE(b.board.configure() == HalStatus::kOk);
  REQUIRE(b.board.activate() == HalStatus::kOk);
  hal::JointsState s;
  REQUIRE(b.board.read(s) == HalStatus::kOk);
  // Joint 2 at 90 % of its velocity limit for 0.2 s, with the matching feed-forward.
  const double v = 0.9 * b.model.limits()[1].velocity;
  std::uint32_t seq = 0;
  Vector7d q = b.q_init;
  for (int k = 0; k < 200; ++k) {
    q[1] += v * 0.001;
    hal::JointsCommand c = track(q, ++seq);
    c.dq_ff[1] = v;
    REQUIRE(b.board.write(c) == HalStatus::kOk);
    REQUIRE(b.board.read(s) == HalStatus::kOk);
    REQUIRE(s.allEnabled());
  }
  CHECK(std::abs(b.plant.q()[1] - b.q_init[1]) > 0.5 * v * 0.2);
}

TEST_CASE_METHOD(test::MujocoTest,
                 "Sessions: a link start after the watchdog ended a session enables no drive") {
  EmulatorThread emu(false, 10.0, 60.0);
  hal::UdpJointsController pc(pcConfig(emu.boardPort(), false));
  REQUIRE(pc.configure() == HalStatus::kOk);
  REQUIRE(pc.activate() == HalStatus::kOk);
  hal::JointsState s;
  pc.read(s);
  for (int k = 0; k < 100; ++k) {
    pc.read(s);
    pc.write(track(emu.emulated.q_init, static_cast<std::uint32_t>(k + 1)));
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  // The PC goes silent: hold after 10 ms, brakes and the session's end after 60 ms.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  // Any host now links (a stranger's socket, the protocol of today's PC).
  hal::UdpSocket stranger;
  std::string error;
  REQUIRE(stranger.open(hal::UdpAddress{0x7F000001u, 0}, error));
  hal::JointsCommand link;
  link.c_js = JointSpaceCommand::kHold;
  std::array<std::uint8_t, hal::wire::kCommandSize> tx{};
  hal::wire::encodeCommand(link, 1, tx, hal::wire::link_flags::kLinkStart);
  REQUIRE(stranger.sendTo(tx, hal::UdpAddress{0x7F000001u, emu.boardPort()}));
  // Every state the stranger gets (the answer to its link start, then one per period until
  // the watchdog ends its silent session again) shows the drives off and the brakes on.
  std::array<std::uint8_t, hal::wire::kMaxDatagramSize> rx{};
  int states = 0, enabled = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(100);
  while (std::chrono::steady_clock::now() < until) {
    if (!stranger.waitReadable(std::chrono::microseconds(5000))) continue;
    std::size_t size = 0;
    hal::UdpAddress from;
    while (stranger.receiveFrom(rx, size, from) == hal::UdpSocket::Receive::kDatagram) {
      hal::JointsState got;
      if (size > rx.size() || hal::wire::decodeState(std::span<const std::uint8_t>(rx.data(), size),
                                                     got) != hal::wire::DecodeResult::kOk) {
        continue;
      }
      ++states;
      if (got.allEnabled() || !got.anyBrakeEngaged()) ++enabled;
    }
  }
  emu.join();
  INFO(sim::emulatorReportJson(emu.report, false) << "; states to the stranger: " << states);
  REQUIRE(emu.report.watchdog_brakes >= 1);
  CHECK(enabled == 0);
  // Whether or not the stranger got a session, the drives stayed off and the brakes on.
  hal::JointsState last;
  emu.emulated.board.read(last);
  CHECK(emu.emulated.board.firmware().mode() == JointSpaceCommand::kDrivesOff);
  CHECK_FALSE(last.allEnabled());
  CHECK(last.anyBrakeEngaged());
}

TEST_CASE_METHOD(test::MujocoTest,
                 "Sessions: commands with the PC's forged source address are not obeyed") {
  if (!rawSocketsAllowed()) return;
  EmulatorThread emu(true);
  hal::UdpJointsController pc(pcConfig(emu.boardPort(), true));
  REQUIRE(pc.configure() == HalStatus::kOk);
  REQUIRE(pc.activate() == HalStatus::kOk);
  hal::JointsState s;
  REQUIRE(pc.read(s) == HalStatus::kOk);
  const Vector7d q_held = s.q_s;
  std::uint32_t seq = 0;
  for (int k = 0; k < 20; ++k) {
    REQUIRE(pc.write(track(q_held, ++seq)) == HalStatus::kOk);
    REQUIRE(pc.read(s) == HalStatus::kOk);
  }
  const double q2_before = emu.emulated.plant.q()[1];
  // A blind attacker in the cabinet: today's frames, the PC's address and port, sequences
  // ahead of the PC's, joint 2 driven 0.1 rad away at 1 mrad per command (within limits).
  test::RawUdpForger forger;
  const std::uint16_t pc_port = pc.localAddress().port;
  int tried = 0;
  for (int k = 1; k <= 100; ++k) {
    hal::JointsCommand c = track(q_held, seq + 1000u + static_cast<std::uint32_t>(k));
    c.q_sd[1] += 0.001 * k;
    std::array<std::uint8_t, hal::wire::kCommandSize> tx{};
    hal::wire::encodeCommand(c, 5000u + static_cast<std::uint64_t>(k), tx);
    REQUIRE(forger.send(pc_port, emu.boardPort(), tx));
    ++tried;
    std::this_thread::sleep_for(std::chrono::microseconds(300));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const double moved = std::abs(emu.emulated.plant.q()[1] - q2_before);
  emu.join();
  INFO("tried " << tried << ", joint 2 moved " << moved << " rad; "
                << sim::emulatorReportJson(emu.report, true));
  CHECK(moved < 0.002);
  CHECK(emu.report.link.rejected.total() >= static_cast<std::uint64_t>(tried));
  CHECK(emu.report.commands == seq);  // only the PC's own
}

TEST_CASE_METHOD(test::MujocoTest,
                 "Sessions: a recorded command replayed after a re-link is not obeyed") {
  if (!rawSocketsAllowed()) return;
  EmulatorThread emu(true);
  test::LoopbackSniffer sniffer(emu.boardPort());
  hal::UdpJointsController pc(pcConfig(emu.boardPort(), true));
  REQUIRE(pc.configure() == HalStatus::kOk);
  REQUIRE(pc.activate() == HalStatus::kOk);
  hal::JointsState s;
  REQUIRE(pc.read(s) == HalStatus::kOk);
  const Vector7d q_held = s.q_s;
  std::uint32_t seq = 0;
  for (int k = 0; k < 20; ++k) {
    Vector7d q = q_held;
    q[1] += 0.0005 * k;
    REQUIRE(pc.write(track(q, ++seq)) == HalStatus::kOk);
    REQUIRE(pc.read(s) == HalStatus::kOk);
  }
  REQUIRE(pc.deactivate() == HalStatus::kOk);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  // The attacker kept the session's datagrams; the PC links again.
  const auto recorded = sniffer.drain(std::chrono::milliseconds(100));
  REQUIRE(recorded.size() >= 20);
  REQUIRE(pc.activate() == HalStatus::kOk);
  REQUIRE(pc.read(s) == HalStatus::kOk);
  // Replays the 15th datagram of the old session (a Track command) from the PC's address.
  test::RawUdpForger forger;
  const auto& replayed = recorded[15];
  REQUIRE(forger.send(replayed.from_port, emu.boardPort(), replayed.payload));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  emu.join();
  INFO(sim::emulatorReportJson(emu.report, true));
  // The board applied the PC's 20 commands and its drives-off, nothing else.
  CHECK(emu.report.commands == seq + 1);
}

TEST_CASE_METHOD(test::MujocoTest,
                 "Sessions: the PC does not take a forged state from the board's address") {
  if (!rawSocketsAllowed()) return;
  EmulatorThread emu(true);
  hal::UdpJointsController pc(pcConfig(emu.boardPort(), true));
  REQUIRE(pc.configure() == HalStatus::kOk);
  REQUIRE(pc.activate() == HalStatus::kOk);
  hal::JointsState s;
  REQUIRE(pc.read(s) == HalStatus::kOk);
  const Vector7d q_held = s.q_s;
  test::RawUdpForger forger;
  // States in today's frames with the emergency button pressed and the F/T reading 30 N,
  // state sequences far ahead of the board's, sent from the board's port.
  hal::JointsState forged = s;
  forged.digital_inputs |= digital_inputs::kEmergencyButton;
  forged.ft.wrench_ft[2] = 30.0;
  std::uint32_t seq = 0;
  bool saw_forged = false;
  HalStatus worst = HalStatus::kOk;
  for (int k = 0; k < 30; ++k) {
    std::array<std::uint8_t, hal::wire::kStateSize> tx{};
    forged.sequence_echo = seq;
    hal::wire::encodeState(forged, 100000u + static_cast<std::uint32_t>(k), tx);
    REQUIRE(forger.send(emu.boardPort(), pc.localAddress().port, tx));
    REQUIRE(pc.write(track(q_held, ++seq)) == HalStatus::kOk);
    const HalStatus h = pc.read(s);
    if (h != HalStatus::kOk) worst = h;
    if (h == HalStatus::kOk &&
        (s.input(digital_inputs::kEmergencyButton) || std::abs(s.ft.wrench_ft[2] - 30.0) < 1e-9)) {
      saw_forged = true;
    }
  }
  INFO("PC link: " << pc.lastError());
  CHECK_FALSE(saw_forged);
  CHECK(worst == HalStatus::kOk);  // the real states kept coming and were taken
}

TEST_CASE_METHOD(test::MujocoTest,
                 "Sessions: a PC that died without its link end does not lock the board") {
  EmulatorThread emu(true);
  {
    hal::UdpJointsController first(pcConfig(emu.boardPort(), true));
    REQUIRE(first.configure() == HalStatus::kOk);
    REQUIRE(first.activate() == HalStatus::kOk);
    hal::JointsState s;
    REQUIRE(first.read(s) == HalStatus::kOk);
    REQUIRE(first.write(track(s.q_s, 1)) == HalStatus::kOk);
    REQUIRE(first.read(s) == HalStatus::kOk);
  }  // gone without deactivate(): no link end
  // The next PC's link start is refused while the session is fresh, and taken once it has
  // been silent for 500 ms (lockstep runs no watchdog); activate() retries for 1 s.
  hal::UdpJointsController second(pcConfig(emu.boardPort(), true));
  REQUIRE(second.configure() == HalStatus::kOk);
  REQUIRE(second.activate() == HalStatus::kOk);
  hal::JointsState s;
  REQUIRE(second.read(s) == HalStatus::kOk);
  REQUIRE(second.write(track(s.q_s, 1)) == HalStatus::kOk);
  REQUIRE(second.read(s) == HalStatus::kOk);
  emu.join();
  CHECK(emu.report.link.sessions_started == 2);
  CHECK(emu.report.link.sessions_ended == 1);
}

TEST_CASE_METHOD(test::MujocoTest, "Sessions: the lockstep emulator serves a second PC session") {
  EmulatorThread emu(true);
  for (int session = 0; session < 2; ++session) {
    INFO("session " << session + 1);
    hal::UdpJointsController pc(pcConfig(emu.boardPort(), true));  // a new socket each time
    REQUIRE(pc.configure() == HalStatus::kOk);
    REQUIRE(pc.activate() == HalStatus::kOk);
    hal::JointsState s;
    REQUIRE(pc.read(s) == HalStatus::kOk);
    const Vector7d q = s.q_s;
    for (int k = 0; k < 20; ++k) {
      REQUIRE(pc.write(track(q, static_cast<std::uint32_t>(k + 1))) == HalStatus::kOk);
      REQUIRE(pc.read(s) == HalStatus::kOk);
    }
    REQUIRE(pc.deactivate() == HalStatus::kOk);
  }
}

// ---- Version 2: what a forger can still do, and what the key stops (issue 15) -----------

namespace {

// The figures of one attack on a lockstep emulator while the PC tracks where the arm is.
struct Figures {
  int tried = 0;
  std::uint64_t accepted = 0;  // forged commands the board applied
  std::uint64_t rejected = 0;  // the board's rejections
  double moved = 0.0;          // joint 2 [rad]
};

// `forge(forger, pc_port, board_port, session, sequence, q_held)` sends the forged
// commands (forged source: the PC's port) and returns how many.
template <typename Forge>
Figures attackBoard(const hal::LinkKey* key, Forge forge) {
  EmulatorThread emu(true, 10, 100, key);
  hal::UdpJointsController pc(pcConfig(emu.boardPort(), true, key));
  REQUIRE(pc.configure() == HalStatus::kOk);
  REQUIRE(pc.activate() == HalStatus::kOk);
  hal::JointsState s;
  REQUIRE(pc.read(s) == HalStatus::kOk);
  const Vector7d q_held = s.q_s;
  std::uint32_t seq = 0;
  for (int k = 0; k < 20; ++k) {
    REQUIRE(pc.write(track(q_held, ++seq)) == HalStatus::kOk);
    REQUIRE(pc.read(s) == HalStatus::kOk);
  }
  const double q2 = emu.emulated.plant.q()[1];
  test::RawUdpForger forger;
  Figures f;
  f.tried = forge(forger, pc.localAddress().port, emu.boardPort(), pc.sessionId(), seq, q_held);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  f.moved = std::abs(emu.emulated.plant.q()[1] - q2);
  emu.join();
  f.accepted = emu.report.commands - seq;
  f.rejected = emu.report.link.rejected.total();
  return f;
}

// Forged v2 Track commands driving joint 2 away at 1 mrad each (within the limits), with
// session ids from `session(k)`, sequences ahead of the PC's, a MAC under `key` if given.
template <typename Session>
int forgeCommands(test::RawUdpForger& forger, std::uint16_t pc_port, std::uint16_t board_port,
                  std::uint32_t seq, const Vector7d& q_held, int n, Session session,
                  const hal::LinkKey* key) {
  std::array<std::uint8_t, hal::wire::kMaxDatagramSize> tx{};
  for (int k = 1; k <= n; ++k) {
    hal::JointsCommand c = track(q_held, seq + static_cast<std::uint32_t>(k));
    c.q_sd[1] += 0.001 * std::min(k, 100);
    hal::wire::FrameHeader h;
    h.session = session(k);
    h.tick = 5000u + static_cast<std::uint64_t>(k);
    const std::size_t size = hal::wire::encodeCommandFrame(c, h, tx, key);
    REQUIRE(forger.send(pc_port, board_port, std::span<const std::uint8_t>(tx.data(), size)));
    if (k % 10 == 0) std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  return n;
}

}  // namespace

TEST_CASE_METHOD(test::MujocoTest,
                 "Attack figures: blind and on-path forgers, with and without the key") {
  if (!rawSocketsAllowed()) return;
  hal::LinkKey key, wrong;
  key.bytes.fill(0x11);
  wrong.bytes.fill(0x12);
  std::mt19937 rng(15);
  // 1. Blind, no key: the session id guessed (2000 random guesses).
  const Figures blind = attackBoard(
      nullptr, [&](auto& forger, auto pc, auto board, auto, auto seq, const Vector7d& q) {
        return forgeCommands(
            forger, pc, board, seq, q, 2000, [&](int) { return static_cast<std::uint32_t>(rng()); },
            nullptr);
      });
  // 2. On path, no key: the attacker reads the session id off the wire (what remains).
  const Figures on_path = attackBoard(
      nullptr, [&](auto& forger, auto pc, auto board, auto id, auto seq, const Vector7d& q) {
        return forgeCommands(
            forger, pc, board, seq, q, 100, [&](int) { return id; }, nullptr);
      });
  // 3. On path, with the key configured: the right session id, no MAC or a MAC under
  //    another key.
  const Figures keyed = attackBoard(
      &key, [&](auto& forger, auto pc, auto board, auto id, auto seq, const Vector7d& q) {
        return forgeCommands(
                   forger, pc, board, seq, q, 100, [&](int) { return id; }, nullptr) +
               forgeCommands(
                   forger, pc, board, seq + 100, q, 100, [&](int) { return id; }, &wrong);
      });
  WARN("attack: tried / rejected / accepted, joint 2 moved\n"
       << "  blind v2 forger, no key:   " << blind.tried << " / " << blind.rejected << " / "
       << blind.accepted << ", " << blind.moved << " rad\n"
       << "  on-path forger, no key:    " << on_path.tried << " / " << on_path.rejected << " / "
       << on_path.accepted << ", " << on_path.moved << " rad (documented: what remains)\n"
       << "  on-path forger, with key:  " << keyed.tried << " / " << keyed.rejected << " / "
       << keyed.accepted << ", " << keyed.moved << " rad");
  CHECK(blind.accepted == 0);
  CHECK(blind.rejected >= static_cast<std::uint64_t>(blind.tried));
  CHECK(blind.moved < 0.002);
  CHECK(keyed.accepted == 0);
  CHECK(keyed.rejected >= static_cast<std::uint64_t>(keyed.tried));
  CHECK(keyed.moved < 0.002);
  // Without a key an attacker who reads the traffic can still command the board: the
  // protocol document says so; this pins it so that the document stays true.
  CHECK(on_path.accepted > 0);
}

TEST_CASE_METHOD(test::MujocoTest,
                 "With the key, the PC refuses a forged state that has the right session id") {
  if (!rawSocketsAllowed()) return;
  hal::LinkKey key, wrong;
  key.bytes.fill(0x21);
  wrong.bytes.fill(0x22);
  EmulatorThread emu(true, 10, 100, &key);
  hal::UdpJointsController pc(pcConfig(emu.boardPort(), true, &key));
  REQUIRE(pc.configure() == HalStatus::kOk);
  REQUIRE(pc.activate() == HalStatus::kOk);
  hal::JointsState s;
  REQUIRE(pc.read(s) == HalStatus::kOk);
  const Vector7d q_held = s.q_s;
  hal::JointsState forged = s;
  forged.digital_inputs |= digital_inputs::kEmergencyButton;
  test::RawUdpForger forger;
  std::array<std::uint8_t, hal::wire::kMaxDatagramSize> tx{};
  bool saw_forged = false;
  int tried = 0;
  for (std::uint32_t seq = 1; seq <= 30; ++seq) {
    hal::wire::FrameHeader h;
    h.session = pc.sessionId();  // read off the wire by an attacker on the path
    const std::size_t n =
        hal::wire::encodeStateFrame(forged, 100000u + seq, h, tx, seq % 2 ? &wrong : nullptr);
    REQUIRE(forger.send(emu.boardPort(), pc.localAddress().port,
                        std::span<const std::uint8_t>(tx.data(), n)));
    ++tried;
    REQUIRE(pc.write(track(q_held, seq)) == HalStatus::kOk);
    REQUIRE(pc.read(s) == HalStatus::kOk);
    saw_forged = saw_forged || s.input(digital_inputs::kEmergencyButton);
  }
  WARN("forged states to the PC with the key: tried "
       << tried << ", rejected (auth) " << pc.stats().rejected[hal::wire::RejectReason::kBadAuth]
       << ", taken " << (saw_forged ? "some" : "0"));
  CHECK_FALSE(saw_forged);
  CHECK(pc.stats().rejected[hal::wire::RejectReason::kBadAuth] ==
        static_cast<std::uint64_t>(tried));
}
