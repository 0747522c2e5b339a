// The simulated network (sim/network.hpp, sim/teleop_network.hpp) with the two ends of
// the channel: the doctor's (sim/master_end.hpp) and the PC's (controller/teleop_slave.hpp),
// wired as a run wires them. The oracles: the links' timing on the grid, binomial loss,
// the wave relations in closed form and the energy balance.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <deque>
#include <numbers>
#include <utility>
#include <vector>

#include "remedi/controller/teleop_slave.hpp"
#include "remedi/sim/force_feedback.hpp"
#include "remedi/sim/network.hpp"
#include "remedi/sim/teleop_network.hpp"
#include "support/alloc_counter.hpp"

using namespace remedi;
using namespace remedi::sim;
using Catch::Matchers::Contains;

namespace {

constexpr double kDt = 0.001;
constexpr double kPi = std::numbers::pi;

LinkProfile profile(double latency, double jitter = 0.0, double loss = 0.0,
                    std::uint64_t seed = 1) {
  LinkProfile p;
  p.latency = latency;
  p.jitter = jitter;
  p.loss = loss;
  p.seed = seed;
  return p;
}

/// The message a sender stamps at tick k: seq k + 1, t_send k dt.
MasterMessage stamped(std::int64_t k) {
  MasterMessage m;
  m.seq = static_cast<std::uint32_t>(k + 1);
  m.t_send = static_cast<double>(k) * kDt;
  return m;
}

/// Sends one message per tick for `ticks` ticks and returns (seq, delivery tick) in the
/// order of delivery, then flushes.
std::vector<std::pair<std::uint32_t, std::int64_t>> run(DelayLine<MasterMessage>& line, int ticks) {
  std::vector<std::pair<std::uint32_t, std::int64_t>> out;
  out.reserve(static_cast<std::size_t>(ticks));
  for (std::int64_t k = 0; k < ticks + 10000; ++k) {
    line.deliver(k,
                 [&](const MasterMessage& m, bool, std::int64_t) { out.emplace_back(m.seq, k); });
    if (k < ticks) line.send(stamped(k), k);
  }
  return out;
}

/// Both ends' wave bookkeeping.
struct WaveState {
  Vector3d u_m, v_m, u_s, v_s;
  double master_port, slave_port, forward_sent, forward_out, backward_sent, backward_out;
  /// Energy the channel holds: master_port - slave_port >= 0 when passive.
  double stored() const { return master_port - slave_port; }
};

/// The whole channel: the doctor's end and the network (TeleopNetwork), and the PC's end,
/// stepped as a run steps them: the master end first in a tick, then the slave end.
class Channel {
 public:
  explicit Channel(const ChannelParams& p = {}) : net_(p), slave_(p, p.dt) {}
  const MasterEnd& masterStep(double t, const MasterSample& m) { return net_.masterStep(t, m); }
  const SlaveEnd& slaveStep(double t, const Vector3d& f_s_S0, bool coupled) {
    const SlaveEnd& se = slave_.step(t, net_.toSlave(t), f_s_S0, coupled);
    net_.fromSlave(t, slave_.reply());
    return se;
  }
  const MasterEnd& master() const { return net_.master(); }
  const SlaveEnd& slave() const { return slave_.state(); }
  WaveState wave() const {
    const MasterWave& m = net_.masterEnd().wave();
    const SlaveWave& s = slave_.wave();
    return {m.u_m,        m.v_m,          s.u_s,         s.v_s,           m.master_port,
            s.slave_port, m.forward_sent, s.forward_out, s.backward_sent, m.backward_out};
  }
  const LinkStats& forwardStats() const { return net_.forwardStats(); }
  const LinkStats& backwardStats() const { return net_.backwardStats(); }
  void setLinkDown(bool down) { net_.setLinkDown(down); }

 private:
  TeleopNetwork net_;
  SlaveChannelEnd slave_;
};

/// A master hand whose position is the sum of its velocities (x[k+1] = x[k] + dt v[k]), so
/// that reconstruction from velocity can be exact.
struct ConsistentHand {
  MasterSample m;
  Vector3d amplitude = Vector3d(0.03, 0.01, 0.05);  // [m/s]
  void advance(int k) {
    const double t = k * kDt;
    m.x_m += kDt * m.dx_m;
    m.dx_m = Vector3d(amplitude.x() * std::sin(3.0 * t), amplitude.y() * std::cos(5.0 * t),
                      -amplitude.z() * std::sin(2.0 * t));
  }
};

/// A skin below z = 0 with stiffness k: the force on a probe at x (S0) [N].
Vector3d skin(const Vector3d& x, double k = 800.0) {
  return Vector3d(0.0, 0.0, k * std::max(0.0, -x.z()));
}

}  // namespace

TEST_CASE("Delay: a message sent at tick k arrives exactly at k + latency on the grid") {
  ChannelParams p;
  p.forward = profile(0.1);
  p.backward = profile(0.05);
  Channel ch(p);
  MasterSample m;
  for (int k = 0; k < 1000; ++k) {
    const double t = k * kDt;
    m.x_m = Vector3d(k, 0, 0);
    const MasterEnd& me = ch.masterStep(t, m);
    if (k >= 50 + 1) {  // the slave's first message left at tick 0 of its step
      REQUIRE(me.fresh);
      CHECK(me.f_s.x() == k - 50);
      CHECK(me.age == Approx(0.05));
    } else if (k < 50) {
      CHECK_FALSE(me.received_any);
    }
    const SlaveEnd& se = ch.slaveStep(t, Vector3d(k, 0, 0), true);
    if (k >= 100) {
      REQUIRE(se.fresh);
      CHECK(se.master.x_m.x() == k - 100);
      CHECK(se.age == Approx(0.1));
    } else {
      CHECK_FALSE(se.received_any);
    }
  }
  CHECK(ch.forwardStats().stale == 0);
  CHECK(ch.forwardStats().lost == 0);

  // Zero latency: forward within the same tick; backward at the next master step, as the
  // master end runs first in a tick.
  ChannelParams z;
  Channel now(z);
  m.x_m = Vector3d(7, 0, 0);
  now.masterStep(0.0, m);
  CHECK(now.slaveStep(0.0, Vector3d(3, 0, 0), true).master.x_m.x() == 7);
  CHECK(now.masterStep(kDt, m).f_s.x() == 3);
}

TEST_CASE("Loss: the lost fraction of a seeded profile matches its probability") {
  for (double loss : {0.02, 0.2, 0.5}) {
    DelayLine<MasterMessage> line(profile(0.01, 0.0, loss, 42), kDt, "test");
    const int n = 200000;
    const auto got = run(line, n);
    const double rate = static_cast<double>(line.stats().lost) / n;
    const double sigma = std::sqrt(loss * (1.0 - loss) / n);
    CHECK(std::abs(rate - loss) < 4.0 * sigma);
    CHECK(line.stats().lost + got.size() == static_cast<std::size_t>(n));
    CHECK(line.stats().overflow == 0);
  }
  DelayLine<MasterMessage> all(profile(0.0, 0.0, 1.0), kDt, "test");
  CHECK(run(all, 100).empty());
}

TEST_CASE("Reordering happens only with jitter - delays stay within latency + jitter") {
  DelayLine<MasterMessage> plain(profile(0.05, 0.0, 0.1, 3), kDt, "test");
  const auto a = run(plain, 20000);
  CHECK(plain.stats().stale == 0);
  CHECK(std::is_sorted(a.begin(), a.end()));

  DelayLine<MasterMessage> jittery(profile(0.05, 0.02, 0.1, 3), kDt, "test");
  std::int64_t lo = 1 << 30, hi = 0;
  double sum = 0.0;
  std::size_t count = 0;
  for (std::int64_t k = 0; k < 30000; ++k) {
    jittery.deliver(k, [&](const MasterMessage& m, bool, std::int64_t sent) {
      CHECK(std::llround(m.t_send / kDt) == sent);
      lo = std::min(lo, k - sent);
      hi = std::max(hi, k - sent);
      sum += static_cast<double>(k - sent);
      ++count;
    });
    if (k < 20000) jittery.send(stamped(k), k);
  }
  CHECK(jittery.stats().stale > 1000);  // 20 ms of jitter against 1 ms sends
  CHECK(lo >= 50);                      // 50 only for a jitter draw of exactly 0
  CHECK(lo <= 51);
  CHECK(hi == 70);
  CHECK(sum / static_cast<double>(count) == Approx(60.5).margin(0.2));  // uniform, then ceil
  CHECK(jittery.stats().max_in_flight <= jittery.capacity());
  CHECK(jittery.stats().overflow == 0);
}

TEST_CASE("Determinism: the same seed gives the same deliveries, loss independent of jitter") {
  DelayLine<MasterMessage> a(profile(0.03, 0.01, 0.1, 99), kDt, "a");
  DelayLine<MasterMessage> b(profile(0.03, 0.01, 0.1, 99), kDt, "b");
  DelayLine<MasterMessage> c(profile(0.03, 0.01, 0.1, 100), kDt, "c");
  const auto ra = run(a, 5000), rb = run(b, 5000), rc = run(c, 5000);
  CHECK(ra == rb);
  CHECK(ra != rc);
  // The two draws per message are always made, so the same seed loses the same messages
  // with or without jitter.
  DelayLine<MasterMessage> d(profile(0.03, 0.0, 0.1, 99), kDt, "d");
  auto rd = run(d, 5000);
  auto seqs = [](auto v) {
    std::vector<std::uint32_t> s;
    for (const auto& e : v) s.push_back(e.first);
    std::sort(s.begin(), s.end());
    return s;
  };
  CHECK(seqs(ra) == seqs(rd));
}

TEST_CASE("Outage: a link that is down loses everything - afterwards the same pattern") {
  // The same seeded lossy, jittery link twice, one of them down for ticks [200, 500).
  DelayLine<MasterMessage> plain(profile(0.02, 0.005, 0.2, 7), kDt, "test");
  DelayLine<MasterMessage> cut(profile(0.02, 0.005, 0.2, 7), kDt, "test");
  std::vector<std::uint32_t> a, b;
  std::int64_t delivered_late = 0;
  for (std::int64_t k = 0; k < 2000; ++k) {
    plain.deliver(k, [&](const MasterMessage& m, bool, std::int64_t) { a.push_back(m.seq); });
    cut.deliver(k, [&](const MasterMessage& m, bool, std::int64_t send) {
      b.push_back(m.seq);
      if (send >= 200 && send < 500) ++delivered_late;
    });
    cut.setDown(k >= 200 && k < 500);
    plain.send(stamped(k), k);
    cut.send(stamped(k), k);
  }
  CHECK(delivered_late == 0);  // nothing sent while down arrives
  CHECK(cut.stats().sent == plain.stats().sent);
  CHECK(cut.stats().lost > plain.stats().lost + 200);  // all 300 of the outage, less the
                                                       // ~20 % the plain link lost anyway
  // After the outage the deliveries are the plain link's, message for message.
  std::vector<std::uint32_t> a_after, b_after;
  for (auto s : a)
    if (s > 540) a_after.push_back(s);
  for (auto s : b)
    if (s > 540) b_after.push_back(s);
  CHECK(a_after == b_after);
  CHECK(!a_after.empty());
}

TEST_CASE("Watchdog: ticks since the last fresh message, at both ends") {
  ChannelParams p;
  p.forward = profile(0.02);
  Channel ch(p);
  MasterSample m;
  for (int k = 0; k < 100; ++k) {
    ch.masterStep(k * kDt, m);
    ch.slaveStep(k * kDt, Vector3d::Zero(), false);
  }
  CHECK(ch.slave().silent_ticks == 0);
  // The master falls silent after tick 99: its last message arrives at tick 119.
  for (int k = 100; k < 400; ++k) ch.slaveStep(k * kDt, Vector3d::Zero(), false);
  CHECK(ch.slave().silent_ticks == 399 - 119);
  CHECK_FALSE(ch.slave().fresh);
  CHECK(ch.master().silent_ticks == 0);  // the master end last ran at tick 99, fresh

  ChannelParams dead;
  dead.forward = profile(0.0, 0.0, 1.0);
  Channel never(dead);
  for (int k = 0; k < 50; ++k) {
    never.masterStep(k * kDt, m);
    never.slaveStep(k * kDt, Vector3d::Zero(), false);
  }
  CHECK(never.slave().silent_ticks == 50);
  CHECK_FALSE(never.slave().received_any);
}

TEST_CASE("Direct mode: the master's signals forward, f_s back in M0") {
  ChannelParams p;
  p.forward = profile(0.01);
  p.backward = profile(0.01);
  p.R_S0_M0 = Eigen::AngleAxisd(kPi / 2, Vector3d::UnitZ()).toRotationMatrix();
  Channel ch(p);
  MasterSample m;
  m.x_m = Vector3d(0.1, 0.2, 0.3);
  m.dx_m = Vector3d(0.01, 0, 0);
  m.phi_m = Vector3d(3.0, 0.1, -0.2);
  m.pedal = true;
  for (int k = 0; k < 30; ++k) {
    ch.masterStep(k * kDt, m);
    ch.slaveStep(k * kDt, Vector3d(0, 5, 0), true);  // 5 N along y of S0 = -x of M0
  }
  const MasterSample& s = ch.slave().master;
  CHECK(s.x_m == m.x_m);
  CHECK(s.dx_m == m.dx_m);
  CHECK(s.phi_m == m.phi_m);
  CHECK(s.pedal);
  CHECK((ch.master().f_s - Vector3d(5, 0, 0)).norm() < 1e-12);
  CHECK(ch.master().coupled);
}

TEST_CASE("Wave: a non-finite master position is shown, never integrated") {
  ChannelParams p;
  p.mode = ChannelMode::kWave;
  Channel ch(p);
  MasterSample m;
  m.x_m = Vector3d(std::nan(""), 0, 0);
  m.dx_m = Vector3d(std::nan(""), 0, 0);
  ch.masterStep(0.0, m);
  CHECK_FALSE(ch.slaveStep(0.0, Vector3d::Zero(), true).master.x_m.allFinite());
  m.x_m = Vector3d(0.1, 0.2, 0.3);
  m.dx_m.setZero();
  for (int k = 1; k < 100; ++k) {
    ch.masterStep(k * kDt, m);
    ch.slaveStep(k * kDt, Vector3d::Zero(), true);
  }
  CHECK((ch.slave().master.x_m - m.x_m).norm() < 1e-15);
  CHECK(ch.wave().stored() >= 0.0);
}

TEST_CASE("Wave: free space under constant delay, x_m* is the delayed x_m, no reflection") {
  ChannelParams p;
  p.mode = ChannelMode::kWave;
  p.forward = profile(0.1);
  p.backward = profile(0.1);
  p.drift_gain = 0.0;
  Channel ch(p);
  ConsistentHand hand;
  std::deque<Vector3d> sent;
  double worst = 0.0, worst_force = 0.0;
  for (int k = 0; k < 4000; ++k) {
    hand.advance(k);
    sent.push_back(hand.m.x_m);
    const MasterEnd& me = ch.masterStep(k * kDt, hand.m);
    worst_force = std::max(worst_force, (me.f_s + p.wave_impedance * hand.m.dx_m).norm());
    const SlaveEnd& se = ch.slaveStep(k * kDt, Vector3d::Zero(), true);
    if (k >= 100) {
      worst = std::max(worst, (se.master.x_m - sent.front()).norm());
      sent.pop_front();
    }
  }
  CHECK(worst < 1e-14);        // matched slave: x'_sd(t) = x'_m(t - T) exactly
  CHECK(worst_force < 1e-14);  // and the hand feels only the wave damping b x'_m
}

TEST_CASE("Wave passivity, constant delay: the port energy is the wave energy in flight") {
  ChannelParams p;
  p.mode = ChannelMode::kWave;
  p.forward = profile(0.05);
  p.backward = profile(0.08);
  p.drift_gain = 0.0;
  Channel ch(p);
  ConsistentHand hand;
  hand.amplitude = Vector3d(0.05, 0.02, 0.15);  // deep into the skin and out again
  std::deque<double> u_energy, v_energy;        // per message sent [J]
  double worst = 0.0, lowest = 0.0, peak_force = 0.0;
  Vector3d f_s = Vector3d::Zero();
  for (int k = 0; k < 8000; ++k) {
    hand.advance(k);
    ch.masterStep(k * kDt, hand.m);
    u_energy.push_back(0.5 * kDt * ch.wave().u_m.squaredNorm());
    const SlaveEnd& se = ch.slaveStep(k * kDt, f_s, true);
    v_energy.push_back(0.5 * kDt * ch.wave().v_s.squaredNorm());
    f_s = skin(se.master.x_m);
    peak_force = std::max(peak_force, f_s.norm());
    if (u_energy.size() > 50) u_energy.pop_front();  // those consumed by now
    if (v_energy.size() > 80) v_energy.pop_front();
    double in_flight = 0.0;
    for (double e : u_energy) in_flight += e;
    for (double e : v_energy) in_flight += e;
    worst = std::max(worst, std::abs(ch.wave().stored() - in_flight));
    lowest = std::min(lowest, ch.wave().stored());
  }
  INFO("peak contact force " << peak_force << " N, stored " << ch.wave().stored() << " J");
  CHECK(peak_force > 20.0);  // a real contact, not a free-space run
  CHECK(worst < 1e-12);
  CHECK(lowest >= 0.0);
}

TEST_CASE("Wave passivity under loss, jitter and reordering: stored energy never negative") {
  ChannelParams p;
  p.mode = ChannelMode::kWave;
  p.forward = profile(0.1, 0.03, 0.1, 5);
  p.backward = profile(0.1, 0.03, 0.1, 6);
  p.drift_gain = 0.0;
  Channel ch(p);
  ConsistentHand hand;
  hand.amplitude = Vector3d(0.05, 0.02, 0.15);
  double lowest = 0.0;
  Vector3d f_s = Vector3d::Zero();
  for (int k = 0; k < 10000; ++k) {
    hand.advance(k);
    ch.masterStep(k * kDt, hand.m);
    const SlaveEnd& se = ch.slaveStep(k * kDt, f_s, true);
    f_s = skin(se.master.x_m);
    const WaveState w = ch.wave();
    lowest = std::min(lowest, w.stored());
    REQUIRE(w.forward_out <= w.forward_sent);
    REQUIRE(w.backward_out <= w.backward_sent);
  }
  CHECK(ch.forwardStats().stale > 0);
  CHECK(ch.forwardStats().lost > 0);
  CHECK(lowest >= 0.0);
  CHECK(ch.wave().stored() > 0.0);
}

TEST_CASE("Wave drift: closed form under a contact force, and the correction removes it") {
  // Master at rest; the patient pushes on the probe with 10 N along +z from 0.2 s to 1.2 s.
  // With a matched slave, x'_sd(k) = x'_m(k - Lf) + (F_e(k - L) - F_e(k)) / (2b), L = Lf + Lb,
  // so x_m* - x_m(delayed) = -(dt / 2b) * (sum of F_e over the last L ticks).
  for (double gain : {0.0, 1.0}) {
    ChannelParams p;
    p.mode = ChannelMode::kWave;
    p.forward = profile(0.1);
    p.backward = profile(0.1);
    p.drift_gain = gain;
    Channel ch(p);
    MasterSample m;
    m.x_m = Vector3d(0.1, 0.0, 0.0);
    std::deque<double> F_e;  // z component of F_e = -f_s, the last 200 ticks
    double worst_formula = 0.0, worst_error = 0.0, end_error = 0.0;
    for (int k = 0; k < 7000; ++k) {
      const double t = k * kDt;
      const double push = (t >= 0.2 && t < (gain > 0.0 ? 7.0 : 1.2)) ? 10.0 : 0.0;
      ch.masterStep(t, m);
      const SlaveEnd& se = ch.slaveStep(t, Vector3d(0, 0, push), true);
      const double error = se.master.x_m.z() - se.x_m_delayed.z();
      double sum = 0.0;
      for (double f : F_e) sum += f;
      if (k >= 100) worst_formula = std::max(worst_formula, std::abs(error + kDt / 40.0 * sum));
      worst_error = std::max(worst_error, std::abs(error));
      end_error = std::abs(error);
      F_e.push_back(-push);
      if (F_e.size() > 200) F_e.pop_front();
    }
    INFO("gain " << gain << ": worst " << worst_error << " m, at the end " << end_error << " m");
    CHECK(worst_error <= 10.0 * 0.2 / 40.0 + 1e-12);  // F T_round / (2b) = 5 cm
    if (gain == 0.0) {
      CHECK(worst_formula < 1e-14);
      CHECK(worst_error == Approx(0.05).margin(1e-12));
      CHECK(end_error < 1e-14);  // a pulse leaves no drift once it has gone round
    } else {
      CHECK(end_error < 1e-3);  // under a steady 10 N the correction removes the 5 cm
    }
  }
}

TEST_CASE("Wave drift under loss and jitter: the correction bounds the position error") {
  double final_error[2] = {0.0, 0.0}, worst_error[2] = {0.0, 0.0};
  for (int i = 0; i < 2; ++i) {
    ChannelParams p;
    p.mode = ChannelMode::kWave;
    p.forward = profile(0.1, 0.02, 0.05, 11);
    p.backward = profile(0.1, 0.02, 0.05, 12);
    p.drift_gain = i == 0 ? 0.0 : 1.0;
    Channel ch(p);
    ConsistentHand hand;
    for (int k = 0; k < 12000; ++k) {
      if (k < 8000) {
        hand.advance(k);
      } else {
        hand.m.dx_m.setZero();  // the hand rests for the last 4 s
      }
      ch.masterStep(k * kDt, hand.m);
      const SlaveEnd& se = ch.slaveStep(k * kDt, Vector3d::Zero(), true);
      const double e = (se.master.x_m - se.x_m_delayed).norm();
      if (se.received_any) worst_error[i] = std::max(worst_error[i], e);
      final_error[i] = e;
    }
  }
  INFO("without correction: worst " << worst_error[0] << " m, final " << final_error[0]
                                    << " m; with: " << worst_error[1] << ", " << final_error[1]);
  CHECK(final_error[0] > 1e-3);  // lost and energy-limited waves leave a drift...
  CHECK(worst_error[1] <= worst_error[0]);
  CHECK(final_error[1] < 1e-4);  // ...which the correction takes out
  CHECK(final_error[1] < 0.05 * final_error[0]);
}

TEST_CASE("Channel rejects bad parameters at set-up") {
  ChannelParams p;
  p.forward.loss = 1.5;
  CHECK_THROWS_WITH(Channel(p),
                    Contains("ChannelParams: forward.loss: expected in [0, 1], got 1.5"));
  p = ChannelParams{};
  p.backward.latency = -0.1;
  CHECK_THROWS_WITH(Channel(p), Contains("ChannelParams: backward.latency: expected >= 0 s"));
  p = ChannelParams{};
  p.wave_impedance = 0.0;
  CHECK_THROWS_WITH(Channel(p), Contains("ChannelParams: wave_impedance: expected > 0 N s/m"));
  p = ChannelParams{};
  p.forward.latency = 10.0;
  CHECK_THROWS_WITH(Channel(p), Contains("forward.latency + jitter: expected <= max_delay"));
}

TEST_CASE("The channel's ticks allocate nothing, in both modes") {
  for (ChannelMode mode : {ChannelMode::kDirect, ChannelMode::kWave}) {
    ChannelParams p;
    p.mode = mode;
    p.forward = profile(0.1, 0.03, 0.1, 1);
    p.backward = profile(0.05, 0.05, 0.2, 2);
    Channel ch(p);
    ConsistentHand hand;
    Vector3d sum = Vector3d::Zero();
    test::AllocationCounter counter;
    for (int k = 0; k < 3000; ++k) {
      hand.advance(k);
      sum += ch.masterStep(k * kDt, hand.m).f_s;
      sum += ch.slaveStep(k * kDt, skin(ch.slave().master.x_m), true).master.x_m;
    }
    CHECK(counter.count() == 0);
    CHECK(sum.allFinite());
    CHECK(ch.forwardStats().overflow == 0);
    CHECK(ch.backwardStats().overflow == 0);
  }
}

// Issue 12, item 5: whatever the mode, delay and jitter, once the slave says "not coupled"
// the device renders exactly nothing within the backward link's latency + jitter; the slave
// sends no force while not coupled; and a slave that falls silent (an outage, a dead PC) is
// taken as not coupled after the feedback timeout, instead of its last force staying on the
// hand.
TEST_CASE("Not coupled: the dummy renders exactly zero within latency + jitter, both modes") {
  for (const ChannelMode mode : {ChannelMode::kDirect, ChannelMode::kWave}) {
    for (const double jitter : {0.0, 0.005}) {
      ChannelParams p;
      p.mode = mode;
      p.forward = profile(0.02, jitter, 0.0, 3);
      p.backward = profile(0.02, jitter, 0.0, 4);
      Channel ch(p);
      ForceFeedback ff;
      MasterSample m;
      m.pedal = true;
      const Vector3d contact(0.0, 0.0, 8.0);  // the patient pushes up on the probe [N]
      const int k_off = 500;                  // the slave decouples here
      const int bound = static_cast<int>(std::ceil((0.02 + jitter) / kDt - 1e-9));
      INFO(toString(mode) << ", jitter " << jitter);
      for (int k = 0; k < 900; ++k) {
        const double t = k * kDt;
        const MasterEnd& me = ch.masterStep(t, m);
        const Vector3d& f = ff.update(me.f_s, me.coupled);
        if (k == k_off - 1) CHECK(f.norm() > 5.0);  // the contact was felt while coupled
        if (k >= k_off + bound) {
          INFO("tick " << k);
          REQUIRE(f == Vector3d::Zero());
          REQUIRE_FALSE(me.coupled);
          if (mode == ChannelMode::kDirect) REQUIRE(me.f_s == Vector3d::Zero());
        }
        ch.slaveStep(t, contact, k < k_off);
      }
    }
  }
}

TEST_CASE("A silent slave: the master takes it as not coupled after the feedback timeout") {
  for (const ChannelMode mode : {ChannelMode::kDirect, ChannelMode::kWave}) {
    ChannelParams p;
    p.mode = mode;
    p.forward = profile(0.02);
    p.backward = profile(0.02, 0.004);
    p.feedback_timeout_ticks = 10;
    Channel ch(p);
    ForceFeedback ff;
    MasterSample m;
    const int k_down = 400;  // the link goes down; the last message arrives ~24 ticks later
    int last_fresh = -1;
    std::vector<bool> zero, timed_out;
    for (int k = 0; k < 700; ++k) {
      if (k == k_down) ch.setLinkDown(true);
      const MasterEnd& me = ch.masterStep(k * kDt, m);
      if (me.fresh) last_fresh = k;
      const Vector3d& f = ff.update(me.f_s, me.coupled);
      if (k > 100 && k < k_down) CHECK(f.norm() > 5.0);
      zero.push_back(f == Vector3d::Zero());
      timed_out.push_back(me.timed_out);
      ch.slaveStep(k * kDt, Vector3d(0, 0, 8), true);
    }
    INFO(toString(mode) << ": last fresh " << last_fresh);
    REQUIRE(last_fresh > k_down);
    // Timed out once silent for more than timeout + the jitter's 4 ticks, and from then on
    // nothing on the hand (the wave may have run out of energy earlier: zero sooner).
    const auto t_out = static_cast<std::size_t>(last_fresh + 10 + 4 + 1);
    CHECK_FALSE(timed_out[t_out - 1]);
    for (std::size_t k = t_out; k < zero.size(); ++k) {
      INFO("tick " << k);
      REQUIRE(timed_out[k]);
      REQUIRE(zero[k]);
    }
    if (mode == ChannelMode::kDirect) CHECK_FALSE(zero[t_out - 1]);  // held until then
  }
  ChannelParams bad;
  bad.feedback_timeout_ticks = -1;
  CHECK_THROWS_WITH(Channel(bad), Contains("ChannelParams: feedback_timeout_ticks"));
}
