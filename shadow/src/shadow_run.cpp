#include "remedi/shadow/shadow_run.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>
#include <variant>

#include <nlohmann/json.hpp>

#include "remedi/controller/decision_maker.hpp"
#include "remedi/scenarios/scenario_events.hpp"

namespace remedi::shadow {

ShadowConfig configFromScenario(const scenarios::Scenario& sc) {
  ShadowConfig c;
  c.scene_path = sc.scene_path;
  c.plant = sc.plant;
  // The central system's commands are known to the operators (and could reach a shadow
  // beside a real arm from the RCCS). The assistant's hands are on the arm from HAND_LEAD, or
  // TOOL_CHANGE, until the next command, plus 0.5 s for the hand to leave the probe: the F/T
  // then measures a hand. A declared tool (a `tool` event with declare: true) becomes the
  // model's probe at the TOOL_CHANGE_DONE after it, as the controller applies it.
  double from = -1.0;
  const scenarios::ToolEvent* declared = nullptr;
  for (const scenarios::TimedEvent& e : sc.timeline) {
    if (const auto* tool = std::get_if<scenarios::ToolEvent>(&e.action)) {
      if (tool->declare) declared = tool;
      continue;
    }
    const auto* rccs = std::get_if<scenarios::RccsEvent>(&e.action);
    if (!rccs) continue;
    if (from >= 0.0) {
      c.hand_lead.emplace_back(from, e.t + 0.5);
      from = -1.0;
    }
    if (rccs->command == RccsCommand::kHandLead || rccs->command == RccsCommand::kToolChange) {
      from = e.t;
    }
    if (rccs->command == RccsCommand::kToolChangeDone && declared != nullptr) {
      c.tools.push_back(ShadowConfig::Tool{e.t, declared->mass, declared->com});
      declared = nullptr;
    }
  }
  if (from >= 0.0) c.hand_lead.emplace_back(from, 1e300);
  // The board's firmware as the engineers configured it (models/firmware.yaml and the
  // scenario's `firmware` section), on the robot model its gravity compensation uses.
  c.model = sc.model;
  c.firmware = sc.firmware;
  return c;
}

ResidualsCsv::~ResidualsCsv() {
  close();
}

std::string ResidualsCsv::header() {
  std::string h = "t,tick,mode,contact,hand_lead";
  for (const char* name : {"eq", "edq", "etau", "fric"}) {
    for (int j = 1; j <= kNumJoints; ++j) h += "," + std::string(name) + std::to_string(j);
  }
  h += ",eft_x,eft_y,eft_z";
  for (int j = 1; j <= kNumJoints; ++j) h += ",tau_fw_res_j" + std::to_string(j);
  h += "\n";
  return h;
}

bool ResidualsCsv::open(const std::string& path, std::string& error) {
  f_ = std::fopen(path.c_str(), "w");
  if (!f_) {
    error = path + ": cannot be written";
    return false;
  }
  buffer_.resize(std::size_t{1} << 16);
  std::setvbuf(f_, buffer_.data(), _IOFBF, buffer_.size());
  const std::string h = header();
  if (std::fputs(h.c_str(), f_) < 0) failed_ = true;
  return true;
}

void ResidualsCsv::write(const Residuals& r) {
  if (!f_) return;
  int n = std::fprintf(f_, "%.3f,%llu,%d,%d,%d", r.t, static_cast<unsigned long long>(r.tick),
                       r.mode, r.contact ? 1 : 0, r.hand_lead ? 1 : 0);
  const Vector7d* vs[] = {&r.e_q, &r.e_dq, &r.r, &r.fric};
  for (const Vector7d* v : vs) {
    for (int j = 0; j < kNumJoints; ++j) n = std::min(n, std::fprintf(f_, ",%.4g", (*v)[j]));
  }
  for (int k = 0; k < 3; ++k) n = std::min(n, std::fprintf(f_, ",%.4g", r.e_f_S0[k]));
  for (int j = 0; j < kNumJoints; ++j) n = std::min(n, std::fprintf(f_, ",%.4g", r.tau_fw[j]));
  if (std::fputc('\n', f_) == EOF || n < 0) failed_ = true;
}

bool ResidualsCsv::close() {
  if (!f_) return !failed_;
  if (std::fclose(f_) != 0) failed_ = true;
  f_ = nullptr;
  return !failed_;
}

namespace {

nlohmann::json vec(const Vector7d& v) {
  nlohmann::json a = nlohmann::json::array();
  for (int j = 0; j < kNumJoints; ++j) a.push_back(v[j]);
  return a;
}
template <std::size_t N>
nlohmann::json arr(const std::array<double, N>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (double x : v) a.push_back(x);
  return a;
}

}  // namespace

std::string shadowJson(const Shadow& s, const ShadowRunResult& res, const ShadowRunOptions& o) {
  nlohmann::json j;
  j["scenario"] = o.scenario_path;
  if (s.haveStart()) {
    j["run"] = {{"name", std::string(s.start().name.data())},
                {"seed", s.start().seed},
                {"scenario_hash", s.start().scenario_hash},
                {"dt", s.start().dt}};
  }
  j["ended"] = res.ended;
  j["stopped"] = res.stopped;
  j["timed_out"] = res.timed_out;
  j["datagrams"] = res.datagrams;
  j["invalid_datagrams"] = res.invalid;
  j["dropped_by_option"] = res.dropped;
  j["ignored_before_late_start"] = res.before_start;
  j["idle_end"] = res.idle;
  j["queue_overflow"] = res.overflow;
  j["receive_buffer_bytes"] = res.receive_buffer;
  j["ticks_received"] = s.ticksReceived();
  j["ticks_observed"] = s.ticksObserved();
  j["lost"] = s.lostTotal();
  j["ft_tared"] = s.tared();
  nlohmann::json bias = nlohmann::json::array();
  for (int k = 0; k < 6; ++k) bias.push_back(s.ftBias()[k]);
  j["ft_bias"] = bias;
  nlohmann::json alarms = nlohmann::json::array();
  for (const Alarm& a : s.alarms()) {
    nlohmann::json x = {{"t", a.t},
                        {"tick", a.tick},
                        {"kind", a.kind},
                        {"residual", a.residual},
                        {"threshold", a.threshold},
                        {"unit", a.unit}};
    if (a.joint > 0) x["joint"] = a.joint;
    if (a.link > 0) x["link"] = a.link;
    if (a.kind == "collision") {
      // The candidates: a force through the next joint's axis loads the same joints.
      nlohmann::json links = nlohmann::json::array({a.link});
      if (a.link < kNumJoints) links.push_back(a.link + 1);
      x["links"] = links;
    }
    if (a.kind == "payload") x["mass_kg"] = a.estimate;
    if (a.kind == "encoder") x["slip_counts"] = a.estimate;
    if (a.kind == "friction") x["extra_friction_Nm"] = a.estimate;
    if (a.kind == "drive") x["predicted_Nm"] = a.estimate;
    alarms.push_back(x);
  }
  j["alarms"] = alarms;
  j["alarm_count"] = s.alarmCount();
  nlohmann::json resyncs = nlohmann::json::array();
  for (const Resync& r : s.resyncs()) {
    resyncs.push_back({{"t", r.t}, {"tick", r.tick}, {"reason", r.reason}, {"lost", r.lost}});
  }
  j["resyncs"] = resyncs;
  j["resync_count"] = s.resyncCount();
  const ShadowParams& P = s.config().params;
  j["thresholds"] = {{"omega_rad_s", P.omega},
                     {"collision_torque_Nm", arr(P.collision_torque)},
                     {"collision_ticks", P.collision_ticks},
                     {"encoder_counts", P.encoder_counts},
                     {"friction_torque_Nm", arr(P.friction_torque)},
                     {"payload_force_N", P.payload_force},
                     {"drive_torque_Nm", arr(P.drive_torque)},
                     {"drive_ticks", P.drive_ticks},
                     {"settle_ticks", P.settle_ticks}};
  j["max_residuals"] = {{"etau_Nm", vec(s.maxAbsR())},
                        {"eq_counts", vec(s.maxAbsEqCounts())},
                        {"fric_Nm", vec(s.maxAbsFric())},
                        {"payload_N", s.maxPayloadForce()},
                        {"tau_fw_Nm", vec(s.maxAbsTauFw())}};
  j["firmware_twin"] = {{"active", s.hasFirmwareTwin()},
                        {"compared_ticks", s.firmwareCompared()},
                        {"syncs", s.firmwareSyncs()}};
  if (!res.error.empty()) j["error"] = res.error;
  return j.dump(2) + "\n";
}

namespace {

// The receiving thread's queue: the socket is drained as fast as datagrams come (a run
// without --realtime mirrors some 60 ticks per millisecond), the model works through them
// at its own pace. Single producer, single consumer.
struct DatagramRing {
  static constexpr std::size_t kSlots = std::size_t{1} << 16;
  static constexpr std::size_t kSlotSize = 512;
  std::vector<std::uint8_t> bytes = std::vector<std::uint8_t>(kSlots * kSlotSize);
  std::vector<std::uint16_t> sizes = std::vector<std::uint16_t>(kSlots);
  std::atomic<std::uint64_t> head{0}, tail{0};  // written by producer / consumer
  std::atomic<std::uint64_t> overflow{0};
};

}  // namespace

ShadowRunResult runShadow(Shadow& shadow, const ShadowRunOptions& o) {
  ShadowRunResult res;
  std::error_code ec;
  std::filesystem::create_directories(o.out_dir, ec);
  hal::UdpSocket socket;
  std::string error;
  if (!socket.open(o.listen, error)) {
    res.error = error;
    return res;
  }
  res.listening = true;
  res.receive_buffer = socket.setReceiveBuffer(16 << 20);
  if (o.on_listening) o.on_listening(socket.localAddress().port);
  ResidualsCsv csv;
  if (!csv.open(o.out_dir + "/residuals.csv", error)) res.error = error;
  const auto t0 = std::chrono::steady_clock::now();
  auto ring = std::make_unique<DatagramRing>();
  std::atomic<bool> quit{false}, socket_failed{false};
  std::atomic<std::int64_t> last_rx_ns{0};
  std::thread receiver([&] {
    while (!quit.load()) {
      if (!socket.waitReadable(std::chrono::milliseconds(20))) continue;
      while (true) {
        const std::uint64_t h = ring->head.load(std::memory_order_relaxed);
        if (h - ring->tail.load(std::memory_order_acquire) >= DatagramRing::kSlots) {
          // Full: take the datagram out of the kernel's queue and count it lost.
          std::array<std::uint8_t, DatagramRing::kSlotSize> sink{};
          std::size_t n = 0;
          hal::UdpAddress from;
          if (socket.receiveFrom(sink, n, from) != hal::UdpSocket::Receive::kDatagram) break;
          ring->overflow.fetch_add(1);
          continue;
        }
        std::uint8_t* slot =
            ring->bytes.data() + (h % DatagramRing::kSlots) * DatagramRing::kSlotSize;
        std::size_t size = 0;
        hal::UdpAddress from;
        const auto got =
            socket.receiveFrom(std::span<std::uint8_t>(slot, DatagramRing::kSlotSize), size, from);
        if (got == hal::UdpSocket::Receive::kEmpty) break;
        if (got == hal::UdpSocket::Receive::kError) {
          socket_failed.store(true);
          quit.store(true);
          break;
        }
        ring->sizes[h % DatagramRing::kSlots] =
            static_cast<std::uint16_t>(std::min(size, DatagramRing::kSlotSize + 1));
        ring->head.store(h + 1, std::memory_order_release);
        last_rx_ns.store(std::chrono::duration_cast<std::chrono::nanoseconds>(
                             std::chrono::steady_clock::now() - t0)
                             .count());
      }
    }
  });
  hal::mirror::StartInfo start;
  hal::mirror::TickInfo tick;
  hal::mirror::EndInfo end;
  Residuals row;
  const auto drop_below = static_cast<std::uint64_t>(std::llround(o.drop * 1000.0));
  bool any = false;
  while (true) {
    // A stop request and the duration are honoured also while datagrams keep coming.
    const double now = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (o.stop && o.stop->load()) {
      res.stopped = true;
      break;
    }
    if (o.duration_s > 0.0 && now >= o.duration_s) {
      res.timed_out = true;
      break;
    }
    const std::uint64_t t = ring->tail.load(std::memory_order_relaxed);
    if (t == ring->head.load(std::memory_order_acquire)) {
      if (socket_failed.load()) {
        res.error = "receive failed (errno " + std::to_string(socket.lastErrno()) + ")";
        break;
      }
      if (any && o.idle_s > 0.0 &&
          now - 1e-9 * static_cast<double>(last_rx_ns.load()) >= o.idle_s) {
        res.idle = true;  // the mirror went silent without its end marker (lost)
        break;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(200));
      continue;
    }
    const std::uint8_t* slot =
        ring->bytes.data() + (t % DatagramRing::kSlots) * DatagramRing::kSlotSize;
    const std::size_t size = ring->sizes[t % DatagramRing::kSlots];
    res.datagrams += 1;
    const auto kind =
        size > DatagramRing::kSlotSize
            ? hal::mirror::Decoded::kInvalid
            : hal::mirror::decode(std::span<const std::uint8_t>(slot, size), start, tick, end);
    ring->tail.store(t + 1, std::memory_order_release);
    bool ended = false;
    switch (kind) {
      case hal::mirror::Decoded::kStart:
        shadow.onStart(start);
        break;
      case hal::mirror::Decoded::kTick:
        any = true;
        if (tick.t < o.late_s) {
          res.before_start += 1;
          break;
        }
        if (drop_below > 0 && tick.tick % 1000 < drop_below) {
          res.dropped += 1;
          break;
        }
        if (shadow.onTick(tick, row)) csv.write(row);
        break;
      case hal::mirror::Decoded::kEnd:
        res.ended = true;
        ended = true;
        break;
      case hal::mirror::Decoded::kInvalid:
        res.invalid += 1;
        break;
    }
    if (ended) break;
  }
  quit.store(true);
  receiver.join();
  res.overflow = ring->overflow.load();
  if (!csv.close() && res.error.empty()) res.error = o.out_dir + "/residuals.csv: write failed";
  const std::string json = shadowJson(shadow, res, o);
  const std::string path = o.out_dir + "/shadow.json";
  std::ofstream f(path + ".tmp");
  f << json;
  f.close();
  if (!f || std::rename((path + ".tmp").c_str(), path.c_str()) != 0) {
    if (res.error.empty()) res.error = path + ": cannot be written";
  }
  return res;
}

}  // namespace remedi::shadow
