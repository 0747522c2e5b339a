#include "remedi/hal/mirror.hpp"

#include <bit>
#include <cerrno>
#include <cstring>

namespace remedi::hal {

namespace mirror {

namespace {

static_assert(std::endian::native == std::endian::little,
              "the mirror's encoder writes the host's bytes: a little-endian host");

template <class T>
void put(std::uint8_t* out, std::size_t at, T v) {
  std::memcpy(out + at, &v, sizeof(T));
}
template <class T>
T get(const std::uint8_t* in, std::size_t at) {
  T v;
  std::memcpy(&v, in + at, sizeof(T));
  return v;
}
void putVec(std::uint8_t* out, std::size_t at, const Vector7d& v) {
  for (int i = 0; i < kNumJoints; ++i)
    put<double>(out, at + 8u * static_cast<std::size_t>(i), v[i]);
}
void getVec(const std::uint8_t* in, std::size_t at, Vector7d& v) {
  for (int i = 0; i < kNumJoints; ++i)
    v[i] = get<double>(in, at + 8u * static_cast<std::size_t>(i));
}
void header(std::uint8_t* out, Type type, std::uint64_t run_id) {
  put<std::uint32_t>(out, 0, kMagic);
  put<std::uint16_t>(out, 4, kVersion);
  put<std::uint16_t>(out, 6, static_cast<std::uint16_t>(type));
  put<std::uint64_t>(out, 8, run_id);
}

}  // namespace

std::size_t encode(const StartInfo& s, std::span<std::uint8_t, kMaxSize> buf) {
  std::uint8_t* out = buf.data();
  std::memset(out, 0, kStartSize);
  header(out, Type::kStart, s.run_id);
  put<double>(out, 16, s.dt);
  put<std::uint64_t>(out, 24, s.seed);
  put<std::uint64_t>(out, 32, s.scenario_hash);
  std::memcpy(out + 40, s.name.data(), kNameSize);
  out[40 + kNameSize - 1] = 0;
  return kStartSize;
}

std::size_t encode(const TickInfo& t, std::span<std::uint8_t, kMaxSize> buf) {
  std::uint8_t* out = buf.data();
  std::memset(out, 0, kTickSize);
  header(out, Type::kTick, t.run_id);
  put<std::uint64_t>(out, 16, t.tick);
  put<double>(out, 24, t.t);
  out[32] = static_cast<std::uint8_t>(t.read_status);
  out[33] = static_cast<std::uint8_t>(t.write_status);
  out[34] = static_cast<std::uint8_t>(t.command.c_js);
  out[35] = t.command.features;
  put<std::uint32_t>(out, 36, t.command.sequence);
  putVec(out, 40, t.command.q_sd);
  putVec(out, 96, t.command.dq_ff);
  const JointsState& st = t.state;
  put<std::uint32_t>(out, 152, st.sequence_echo);
  put<std::uint32_t>(out, 156, st.digital_inputs);
  put<std::uint64_t>(out, 160, st.board_tick);
  out[168] = static_cast<std::uint8_t>(st.c_js);
  out[169] = st.ft.status;
  put<std::uint32_t>(out, 172, st.ft.counter);
  putVec(out, 176, st.q_s);
  putVec(out, 232, st.dq_s);
  putVec(out, 288, st.tau_d);
  for (int k = 0; k < 6; ++k)
    put<double>(out, 344 + 8u * static_cast<std::size_t>(k), st.ft.wrench_ft[k]);
  for (int i = 0; i < kNumJoints; ++i) {
    put<std::uint16_t>(out, 392 + 2u * static_cast<std::size_t>(i),
                       st.joint_flags[static_cast<std::size_t>(i)]);
  }
  return kTickSize;
}

std::size_t encode(const EndInfo& e, std::span<std::uint8_t, kMaxSize> buf) {
  std::uint8_t* out = buf.data();
  std::memset(out, 0, kEndSize);
  header(out, Type::kEnd, e.run_id);
  put<std::uint64_t>(out, 16, e.ticks);
  return kEndSize;
}

Decoded decode(std::span<const std::uint8_t> bytes, StartInfo& start, TickInfo& tick,
               EndInfo& end) {
  const std::uint8_t* in = bytes.data();
  if (bytes.size() < kHeaderSize) return Decoded::kInvalid;
  if (get<std::uint32_t>(in, 0) != kMagic || get<std::uint16_t>(in, 4) != kVersion) {
    return Decoded::kInvalid;
  }
  const auto type = static_cast<Type>(get<std::uint16_t>(in, 6));
  const std::uint64_t run_id = get<std::uint64_t>(in, 8);
  switch (type) {
    case Type::kStart:
      if (bytes.size() != kStartSize) return Decoded::kInvalid;
      start.run_id = run_id;
      start.dt = get<double>(in, 16);
      start.seed = get<std::uint64_t>(in, 24);
      start.scenario_hash = get<std::uint64_t>(in, 32);
      std::memcpy(start.name.data(), in + 40, kNameSize);
      start.name[kNameSize - 1] = 0;
      return Decoded::kStart;
    case Type::kTick: {
      if (bytes.size() != kTickSize) return Decoded::kInvalid;
      if (in[32] > 3 || in[33] > 3 || in[34] >= kNumJointSpaceCommands ||
          in[168] >= kNumJointSpaceCommands) {
        return Decoded::kInvalid;
      }
      tick.run_id = run_id;
      tick.tick = get<std::uint64_t>(in, 16);
      tick.t = get<double>(in, 24);
      tick.read_status = static_cast<HalStatus>(in[32]);
      tick.write_status = static_cast<HalStatus>(in[33]);
      tick.command.c_js = static_cast<JointSpaceCommand>(in[34]);
      tick.command.features = in[35];
      tick.command.sequence = get<std::uint32_t>(in, 36);
      getVec(in, 40, tick.command.q_sd);
      getVec(in, 96, tick.command.dq_ff);
      JointsState& st = tick.state;
      st.sequence_echo = get<std::uint32_t>(in, 152);
      st.digital_inputs = get<std::uint32_t>(in, 156);
      st.board_tick = get<std::uint64_t>(in, 160);
      st.c_js = static_cast<JointSpaceCommand>(in[168]);
      st.ft.status = in[169];
      st.ft.counter = get<std::uint32_t>(in, 172);
      getVec(in, 176, st.q_s);
      getVec(in, 232, st.dq_s);
      getVec(in, 288, st.tau_d);
      for (int k = 0; k < 6; ++k) {
        st.ft.wrench_ft[k] = get<double>(in, 344 + 8u * static_cast<std::size_t>(k));
      }
      for (int i = 0; i < kNumJoints; ++i) {
        st.joint_flags[static_cast<std::size_t>(i)] =
            get<std::uint16_t>(in, 392 + 2u * static_cast<std::size_t>(i));
      }
      return Decoded::kTick;
    }
    case Type::kEnd:
      if (bytes.size() != kEndSize) return Decoded::kInvalid;
      end.run_id = run_id;
      end.ticks = get<std::uint64_t>(in, 16);
      return Decoded::kEnd;
  }
  return Decoded::kInvalid;
}

std::uint64_t fnv1a64(std::string_view text) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (char c : text) {
    h ^= static_cast<std::uint8_t>(c);
    h *= 0x100000001b3ull;
  }
  return h;
}

}  // namespace mirror

bool MirrorJointsController::open(const UdpAddress& shadow, const mirror::StartInfo& start,
                                  std::string& error) {
  UdpAddress any;
  if (!socket_.open(any, error)) return false;
  shadow_ = shadow;
  start_ = start;
  tick_.run_id = start.run_id;
  return true;
}

HalStatus MirrorJointsController::configure() {
  return inner_ ? inner_->configure() : HalStatus::kError;
}

HalStatus MirrorJointsController::activate() {
  if (!inner_) return HalStatus::kError;
  const HalStatus s = inner_->activate();
  if (s == HalStatus::kOk) {
    ended_ = false;
    send(mirror::encode(start_, buffer_));
  }
  return s;
}

HalStatus MirrorJointsController::deactivate() {
  if (!ended_) {
    ended_ = true;
    mirror::EndInfo end;
    end.run_id = start_.run_id;
    end.ticks = stats_.ticks;
    const std::size_t n = mirror::encode(end, buffer_);
    for (int i = 0; i < mirror::kEndRepeats; ++i) send(n);
  }
  return inner_ ? inner_->deactivate() : HalStatus::kError;
}

HalStatus MirrorJointsController::read(JointsState& state) {
  if (!inner_) return HalStatus::kError;
  const HalStatus s = inner_->read(state);
  tick_.read_status = s;
  tick_.state = state;
  return s;
}

HalStatus MirrorJointsController::write(const JointsCommand& command) {
  if (!inner_) return HalStatus::kError;
  const HalStatus s = inner_->write(command);
  tick_.write_status = s;
  tick_.command = command;
  tick_.tick = stats_.ticks;
  tick_.t = static_cast<double>(stats_.ticks) * start_.dt;
  stats_.ticks += 1;
  send(mirror::encode(tick_, buffer_));
  return s;
}

void MirrorJointsController::send(std::size_t size) {
  if (!socket_.isOpen()) return;
  if (socket_.sendTo(std::span<const std::uint8_t>(buffer_.data(), size), shadow_)) {
    stats_.sent += 1;
  } else {
    stats_.send_errors += 1;
    stats_.last_errno = socket_.lastErrno();
  }
}

}  // namespace remedi::hal
