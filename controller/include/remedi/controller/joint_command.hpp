// The joint-space command c_js that the arm decision maker sends to the Position Controller
// (the JointsController board), and the bit flags the board reports per joint. Plain enums
// shared by the PC side, the firmware twin and the wire protocol.
#pragma once

#include <cstdint>

namespace remedi {

/// c_js: what the board does with its drives and brakes (paper section 3.4).
enum class JointSpaceCommand : std::uint8_t {
  kDrivesOff = 0,  ///< drives disabled, brakes engaged: the safe state (Failure, RestMode)
  kRelax = 1,      ///< drives disabled, brakes released: the arm can be moved by hand (it sags)
  kHold = 2,       ///< drives on, hold the position latched when Hold began
  kTrack = 3,      ///< drives on, track q_sd with the velocity feed-forward dq_ff
  kHoming = 4,     ///< drives on, track q_sd (slowly); encoder offsets latch at home-switch edges
};
inline constexpr int kNumJointSpaceCommands = 5;
const char* toString(JointSpaceCommand c);

/// Feature switches carried by every command (bit flags).
namespace features {
inline constexpr std::uint8_t kGravityCompensation = 1u << 0;
inline constexpr std::uint8_t kFrictionCompensation = 1u << 1;
inline constexpr std::uint8_t kClearFaults = 1u << 2;  ///< acknowledge latched board faults
inline constexpr std::uint8_t kDefault = kGravityCompensation | kFrictionCompensation;
}  // namespace features

/// Per-joint status flags reported by the board.
namespace joint_flags {
inline constexpr std::uint16_t kEnabled = 1u << 0;          ///< drive powered and regulating
inline constexpr std::uint16_t kBrakeEngaged = 1u << 1;     ///< brake holding the joint
inline constexpr std::uint16_t kHomed = 1u << 2;            ///< encoder offset latched
inline constexpr std::uint16_t kHomeSwitch = 1u << 3;       ///< home switch input is on
inline constexpr std::uint16_t kAtLimit = 1u << 4;          ///< measured angle beyond a limit
inline constexpr std::uint16_t kFaultOverCurrent = 1u << 5; ///< drive tripped on over-current
inline constexpr std::uint16_t kFaultDrive = 1u << 6;       ///< drive reports any other fault
inline constexpr std::uint16_t kFaultEncoder = 1u << 7;     ///< encoder interface error
inline constexpr std::uint16_t kFaultFollowing = 1u << 8;   ///< |q_sd - q_s| above the limit
/// The board refused a command for this joint (position, velocity or step limit): latched,
/// reported with kFaultDrive (the firmware took the drive off) until features::kClearFaults.
inline constexpr std::uint16_t kFaultCommand = 1u << 9;
/// The drive's thermal protection tripped: the winding is above its temperature limit; the
/// drive takes itself off (issue 15).
inline constexpr std::uint16_t kFaultOverTemperature = 1u << 10;
/// The homed angle disagrees with the home switch beyond the firmware's tolerance: the
/// offset latched at homing is wrong (issue 15).
inline constexpr std::uint16_t kFaultHoming = 1u << 11;
inline constexpr std::uint16_t kAnyFault =
    kFaultOverCurrent | kFaultDrive | kFaultEncoder | kFaultFollowing;
}  // namespace joint_flags

/// Digital inputs of the arm (bit flags).
namespace digital_inputs {
inline constexpr std::uint32_t kArmSecured = 1u << 0;      ///< arm mechanically locked (parked)
/// Emergency: the button's line is low. The button is a normally-closed contact in a loop
/// that holds the board's input high; pressing it opens the loop, and so does a cut wire
/// or an unplugged connector (active-low: a broken line reads "pressed"). The board reports
/// the decoded input here: 1 = line low = stop.
inline constexpr std::uint32_t kEmergencyButton = 1u << 1;
}  // namespace digital_inputs

}  // namespace remedi
