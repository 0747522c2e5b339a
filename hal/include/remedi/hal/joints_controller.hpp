// The seam between the arm's PC and its JointsController board: the PC side's only view of
// the joints. The simulated board (sim::SimJointsController) and the real one over UDP
// (hal::UdpJointsController) both implement it, so a scenario runs unchanged on either.
//
// Timing, the same for both: the PC reads once and writes once per 1 ms tick. A command
// written at tick k is applied by the board for the following 1 ms period; the state that
// read() returns at tick k+1 was sampled at the end of that period (one-tick delay).
#pragma once

#include <array>
#include <cstdint>

#include "remedi/controller/joint_command.hpp"
#include "remedi/controller/types.hpp"

namespace remedi::hal {

/// What a call did. Nothing in the seam throws inside the tick.
enum class HalStatus : std::uint8_t {
  kOk = 0,
  kNoNewData = 1,  ///< read(): no state arrived since the last read; `state` is unchanged
  kNotActive = 2,  ///< read()/write() before activate() or after deactivate()
  kError = 3,      ///< the link or board is unusable (socket error, board fault)
};
const char* toString(HalStatus s);

/// The PC's command for one tick.
struct JointsCommand {
  std::uint32_t sequence = 0;                     ///< increments by one every tick
  JointSpaceCommand c_js = JointSpaceCommand::kDrivesOff;  ///< joint-space command
  Vector7d q_sd = Vector7d::Zero();               ///< desired joint angles [rad]
  Vector7d dq_ff = Vector7d::Zero();              ///< velocity feed-forward [rad/s]
  std::uint8_t features = features::kDefault;     ///< features:: bit flags
};

/// One raw F/T sample as the sensor's electronics deliver it: the wrench that the sensor
/// exerts on the tool mounted below it, in the sensor frame, bias and noise included.
struct FtRawSample {
  Vector6d wrench_ft = Vector6d::Zero();  ///< [f_x f_y f_z] [N], [m_x m_y m_z] [N m]
  std::uint32_t counter = 0;              ///< increments with every new sample
  std::uint8_t status = 0;                ///< ft_status:: bit flags, 0 when healthy
};
namespace ft_status {
inline constexpr std::uint8_t kSaturated = 1u << 0;  ///< a channel hit its range
inline constexpr std::uint8_t kError = 1u << 1;      ///< the sensor reports an error
}  // namespace ft_status

/// The board's state, published once per tick.
struct JointsState {
  std::uint32_t sequence_echo = 0;  ///< sequence of the last command the board applied
  std::uint64_t board_tick = 0;     ///< the board's 1 kHz period counter
  JointSpaceCommand c_js = JointSpaceCommand::kDrivesOff;  ///< the mode the board is in
  Vector7d q_s = Vector7d::Zero();      ///< joint angles from the encoders [rad] (offset until homed)
  Vector7d dq_s = Vector7d::Zero();     ///< velocity estimated from encoder counts [rad/s]
  Vector7d tau_d = Vector7d::Zero();    ///< demanded joint torque after saturation [N m]
  std::array<std::uint16_t, kNumJoints> joint_flags{};  ///< joint_flags:: bit flags
  std::uint32_t digital_inputs = 0;     ///< digital_inputs:: bit flags
  FtRawSample ft;                       ///< latest F/T sample

  bool allEnabled() const;
  bool anyBrakeEngaged() const;
  bool allHomed() const;
  bool input(std::uint32_t bit) const { return (digital_inputs & bit) != 0; }
};

/// The seam. Lifecycle: configure() once, then activate() / deactivate() any number of
/// times; read() and write() once per tick while active.
class JointsController {
 public:
  virtual ~JointsController() = default;
  /// Opens the link / loads the board's parameters. May be slow; never called in the tick.
  virtual HalStatus configure() = 0;
  /// Starts the exchange. The board keeps its mode until the first command arrives; the PC
  /// side copies the first state it reads (q_s) into its command, so that the first Track or
  /// Hold command keeps the arm where it is.
  virtual HalStatus activate() = 0;
  /// Stops the exchange; the board falls back to drives off, brakes on.
  virtual HalStatus deactivate() = 0;
  /// Fills `state` with the newest state from the board.
  virtual HalStatus read(JointsState& state) = 0;
  /// Sends this tick's command.
  virtual HalStatus write(const JointsCommand& command) = 0;
};

}  // namespace remedi::hal
