// The timeline's events: one struct per event type, its fields declared once in its
// serialize() (scenario_fields.hpp), and one row per type in kEventRegistry: its name, the
// PC side it needs, whether it needs the simulated plant, and what it does (the docs). The
// registry is the list of types: EventAction is the variant of its rows' structs.
//
// Adding an event type: its struct here with serialize(), its row in kEventRegistry, and
// its handler in the runner (ScenarioRun's visitor of EventAction, which does not compile
// without it). Keys that exclude or depend on each other say so in serialize()
// (exclusive, onlyIf, when); other rules between keys (a range that depends on another key,
// at least one of several) are a check() overload in scenario_timeline.cpp. The reader, the
// writer of the resolved scenario.yaml, the unknown-key check, the PC-side check and the
// docs' table (docs/scenarios.md, checked by tests/scenarios/test_scenario_docs.cpp) follow.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <span>
#include <string>
#include <tuple>
#include <variant>

#include "remedi/controller/decision_maker.hpp"
#include "remedi/controller/joint_command.hpp"
#include "remedi/controller/types.hpp"
#include "remedi/scenarios/scenario_fields.hpp"

namespace remedi::scenarios {

/// Joints an event applies to: bit i is joint i+1.
using JointMask = std::uint8_t;
inline constexpr JointMask kAllJoints = 0x7f;

namespace event_keys {
inline constexpr double kPi = std::numbers::pi;
inline constexpr double kDay = 86400.0;  ///< the longest time a key takes [s]
inline const Key kJoints{.name = "joints",
                         .doc = "(`all`, the default; a joint number; or a list of them)"};
inline const Key kProfile{.name = "profile", .doc = "`quintic` (the default, the only one)"};
}  // namespace event_keys

enum class MoveProfile : std::uint8_t { kQuintic };
const char* toString(MoveProfile p);
inline constexpr Named<MoveProfile> kMoveProfiles[] = {{"quintic", MoveProfile::kQuintic}};

// ---- Events of the joint level (pc_side: joint_level) -------------------------------------

/// Keep the reference of the selected joints where it is, at rest.
struct JointHoldEvent {
  JointMask joints = kAllJoints;
  template <class A>
  void serialize(A& a) {
    a.joints(event_keys::kJoints, joints);
  }
};

/// Move the reference of the selected joints to q (or by q) over `duration_s`, at rest at
/// both ends.
struct JointMoveEvent {
  JointMask joints = kAllJoints;
  Vector7d q = Vector7d::Zero();  ///< target, or offset when relative [rad]
  bool relative = false;
  double duration_s = 1.0;  ///< [s]
  MoveProfile profile = MoveProfile::kQuintic;
  template <class A>
  void serialize(A& a) {
    using namespace event_keys;
    a.joints(kJoints, joints);
    a.perJoint({.name = "q",
                .dim = Dimension::kAngle,
                .presence = Presence::kRequired,
                .min = -2 * kPi,
                .max = 2 * kPi,
                .missing = "the target angles (q_deg or q_rad)",
                .doc = "per joint (required; within the limits unless relative)"},
               q, joints);
    a.boolean({.name = "relative", .doc = "bool (false: q is the target, true: an offset)"},
              relative);
    a.number({.name = "duration",
              .presence = Presence::kRequired,
              .max = kDay,
              .min_one_tick = true,
              .missing = "the move's duration in s",
              .doc = "s ≥ 0.001 (required)"},
             duration_s);
    a.choice(kProfile, profile, std::span<const Named<MoveProfile>>(kMoveProfiles));
  }
};

/// q_ref = center + amplitude sin(2 pi f (t - t0) + phase) on the selected joints.
struct JointSineEvent {
  JointMask joints = kAllJoints;
  Vector7d amplitude = Vector7d::Zero();     ///< [rad]
  Vector7d frequency_hz = Vector7d::Zero();  ///< [Hz]
  Vector7d phase = Vector7d::Zero();         ///< [rad]
  bool around_current = true;                ///< center = the reference when the event starts
  Vector7d center = Vector7d::Zero();        ///< otherwise [rad]
  static constexpr Named<bool> kAround[] = {{"current", true}, {"init", false}};
  template <class A>
  void serialize(A& a) {
    using namespace event_keys;
    a.joints(kJoints, joints);
    a.perJoint({.name = "amplitude",
                .dim = Dimension::kAngle,
                .presence = Presence::kRequired,
                .min = 0.0,
                .max = kPi,
                .missing = "amplitude_deg or amplitude_rad",
                .doc = "per joint, 0 … π rad (required)"},
               amplitude, joints);
    a.perJoint({.name = "frequency_hz",
                .presence = Presence::kRequired,
                .min = 1e-6,
                .max = 100.0,
                .doc = "per joint, > 0 … 100 (required)"},
               frequency_hz, joints);
    a.perJoint({.name = "phase",
                .dim = Dimension::kAngle,
                .min = -2 * kPi,
                .max = 2 * kPi,
                .doc = "per joint (0)"},
               phase, joints);
    a.exclusive("around", "center", "either around or center_<unit>");
    a.writtenIf(around_current, [&] {
      a.choice({.name = "around",
                .doc = "`current` (the default: the reference when the event starts) or "
                       "`init` (q_init)"},
               around_current, std::span<const Named<bool>>(kAround));
    });
    a.when(around_current, false, [&] {
      a.perJoint({.name = "center",
                  .dim = Dimension::kAngle,
                  .min = -2 * kPi,
                  .max = 2 * kPi,
                  .doc = "per joint, instead of `around`; with it or `init` both extremes "
                         "must lie within the limits"},
                 center, joints);
    });
  }
};

/// Change the joint-space command c_js sent to the board.
struct JointCommandEvent {
  JointSpaceCommand mode = JointSpaceCommand::kTrack;
  static constexpr Named<JointSpaceCommand> kModes[] = {
      {"drives_off", JointSpaceCommand::kDrivesOff},
      {"relax", JointSpaceCommand::kRelax},
      {"hold", JointSpaceCommand::kHold},
      {"track", JointSpaceCommand::kTrack},
      {"homing", JointSpaceCommand::kHoming}};
  template <class A>
  void serialize(A& a) {
    a.choice({.name = "mode",
              .presence = Presence::kRequired,
              .doc = "`drives_off`, `relax`, `hold`, `track`, `homing` (required)"},
             mode, std::span<const Named<JointSpaceCommand>>(kModes));
  }
};

/// Switch features of the board's cascade (JointsCommand::features). -1 leaves it as is.
struct FeaturesEvent {
  std::int8_t friction_compensation = -1;
  std::int8_t gravity_compensation = -1;
  template <class A>
  void serialize(A& a) {
    a.flag({.name = "friction_compensation", .presence = Presence::kOptional, .doc = "bool"},
           friction_compensation);
    a.flag({.name = "gravity_compensation",
            .presence = Presence::kOptional,
            .doc = "bool (at least one of the two; a key left out keeps its value)"},
           gravity_compensation);
  }
};

/// Set digital inputs of the arm (plant side). -1 leaves it as is.
struct InputEvent {
  std::int8_t arm_secured = -1;
  std::int8_t emergency_button = -1;
  template <class A>
  void serialize(A& a) {
    a.flag({.name = "arm_secured", .presence = Presence::kOptional, .doc = "bool"}, arm_secured);
    a.flag({.name = "emergency_button",
            .presence = Presence::kOptional,
            .doc = "bool (at least one of the two)"},
           emergency_button);
  }
};

// ---- Events of the arm manager (pc_side: arm_manager) -------------------------------------

/// An RCCS command for the decision maker (RCCS_CMD).
struct RccsEvent {
  RccsCommand command = RccsCommand::kHold;
  /// Every command but kNone, by its toString() name.
  static std::span<const Named<RccsCommand>> commands();
  template <class A>
  void serialize(A& a) {
    a.choice({.name = "command",
              .presence = Presence::kRequired,
              .what = "an RCCS command",
              .doc = "`STARTUP`, `SHUTDOWN`, `FAILURE`, `RESET`, `HOLD`, `GOTO_INIT_POSE`, "
                     "`HAND_LEAD`, `TOOL_CHANGE`, `TOOL_CHANGE_DONE`, `REMOTE_EXAMINATION`, "
                     "`PARKING` (required)"},
             command, commands());
  }
};

/// A Cartesian reference x_d, R_d for the probe tip (S0), reached over `duration_s` by a
/// quintic (rest to rest) or at once (duration 0). Position and orientation are each
/// unchanged, absolute, or relative to the current reference.
struct ReferenceEvent {
  enum class Position : std::uint8_t { kKeep, kAbsolute, kOffset } position_mode = Position::kKeep;
  Vector3d position = Vector3d::Zero();  ///< the target, or the offset, in S0 [m]
  enum class Rotation : std::uint8_t {
    kKeep,
    kRelative,
    kAbsolute
  } rotation_mode = Rotation::kKeep;
  /// kRelative: rotation vector about the probe's own axes (the current reference's frame)
  /// [rad]; R_1 = R_0 Exp(rotation).
  Vector3d rotation = Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  ///< kAbsolute: R_d itself
  double duration_s = 0.0;                                          ///< [s]; 0 = a step
  MoveProfile profile = MoveProfile::kQuintic;
  template <class A>
  void serialize(A& a) {
    using namespace event_keys;
    a.exclusive("offset", "position", "either position_<unit> (absolute) or offset_<unit>");
    a.exclusive("orientation", "rotation",
                "either rotation_<unit> (relative) or orientation (absolute)");
    a.when(position_mode, Position::kAbsolute, [&] {
      a.vector3({.name = "position",
                 .dim = Dimension::kLength,
                 .min = -3.0,
                 .max = 3.0,
                 .doc = "[x, y, z] (absolute, S0)"},
                position);
    });
    a.when(position_mode, Position::kOffset, [&] {
      a.vector3({.name = "offset",
                 .dim = Dimension::kLength,
                 .min = -2.0,
                 .max = 2.0,
                 .doc = "[dx, dy, dz] (relative to the current reference, S0; not with "
                        "position)"},
                position);
    });
    a.when(rotation_mode, Rotation::kRelative, [&] {
      a.vector3({.name = "rotation",
                 .dim = Dimension::kAngle,
                 .min = -kPi,
                 .max = kPi,
                 .doc = "[rx, ry, rz] (a rotation vector about the probe's own axes x_P, y_P, "
                        "z_P of the current reference: R₁ = R₀ Exp(r), at most 180°)"},
                rotation);
    });
    a.when(rotation_mode, Rotation::kAbsolute, [&] {
      a.quaternion({.name = "orientation",
                    .what = "a unit quaternion [w, x, y, z] (R_d in S0)",
                    .doc = "[w, x, y, z] (absolute R_d, a unit quaternion within 0.001, as the "
                           "log's ref_q* columns; not with rotation); at least one of "
                           "position, offset, rotation, orientation"},
                   orientation);
    });
    a.time({.name = "duration",
            .presence = Presence::kRequired,
            .min = 0.0,
            .max = kDay,
            .missing = "the motion's duration in s (0: a step)",
            .doc = "s ≥ 0 (required; 0 is a step)"},
           duration_s);
    a.choice(kProfile, profile, std::span<const Named<MoveProfile>>(kMoveProfiles));
  }
};

/// Admittance on/off and parameter changes; NaN (or -1 for `enabled`) leaves a value as is.
struct AdmittanceEvent {
  std::int8_t enabled = -1;
  double mass = std::numeric_limits<double>::quiet_NaN();         ///< M [kg]
  double damping = std::numeric_limits<double>::quiet_NaN();      ///< D [N s/m]
  double stiffness = std::numeric_limits<double>::quiet_NaN();    ///< K [N/m]
  double inertia_o = std::numeric_limits<double>::quiet_NaN();    ///< M_o [kg m^2]
  double damping_o = std::numeric_limits<double>::quiet_NaN();    ///< D_o [N m s/rad]
  double stiffness_o = std::numeric_limits<double>::quiet_NaN();  ///< K_o [N m/rad]
  template <class A>
  void serialize(A& a) {
    a.flag({.name = "enabled", .presence = Presence::kOptional, .doc = "bool"}, enabled);
    const auto value = [&a](const char* name, const char* doc, double& member) {
      a.number({.name = name,
                .presence = Presence::kOptional,
                .min = 0.0,
                .max = 1e6,
                .open_min = true,
                .doc = doc},
               member);
    };
    value("mass_kg", "M, > 0", mass);
    value("damping_Ns_m", "D, > 0", damping);
    value("stiffness_N_m", "K, > 0", stiffness);
    value("inertia_kgm2", "M_o, > 0", inertia_o);
    value("damping_Nms_rad", "D_o, > 0", damping_o);
    value("stiffness_Nm_rad", "K_o, > 0 (at least one key; a key left out keeps its value)",
          stiffness_o);
  }
};

// ---- Plant-side events (the assistant, faults) --------------------------------------------

/// The assistant pushes the probe tip with a force (S0) for `duration_s` (0: until the next
/// push event).
struct PushEvent {
  Vector3d force = Vector3d::Zero();  ///< [N]
  double duration_s = 0.0;            ///< [s]
  template <class A>
  void serialize(A& a) {
    using namespace event_keys;
    a.vector3({.name = "force",
               .dim = Dimension::kForce,
               .presence = Presence::kRequired,
               .min = -200.0,
               .max = 200.0,
               .missing = "the push force [fx, fy, fz] in S0",
               .doc = "[fx, fy, fz] (S0, each within ±200 N, required)"},
              force);
    a.time({.name = "duration",
            .presence = Presence::kOptional,
            .max = kDay,
            .min_one_tick = true,
            .doc = "s (without one, until the next `push`)"},
           duration_s);
  }
};

/// The assistant mounts another probe: its mass and centre of mass in the F/T frame.
/// `declare`: the controller is told (ArmController::setNextTool; TOOL_CHANGE_DONE applies
/// it); false only to show what a wrong tool model does.
struct ToolEvent {
  double mass = 0.35;               ///< [kg]
  Vector3d com = Vector3d::Zero();  ///< [m], F/T frame
  bool declare = true;
  template <class A>
  void serialize(A& a) {
    a.number({.name = "mass_kg",
              .presence = Presence::kRequired,
              .min = 0.0,
              .max = 5.0,
              .open_min = true,
              .missing = "the new probe's mass in kg",
              .doc = "0 … 5 (required)"},
             mass);
    a.vector3({.name = "com",
               .dim = Dimension::kLength,
               .presence = Presence::kRequired,
               .min = -0.5,
               .max = 0.5,
               .missing = "the centre of mass [x, y, z] in the F/T frame",
               .doc = "[x, y, z] (the centre of mass in the F/T frame, required)"},
              com);
    a.boolean({.name = "declare", .doc = "bool (true)"}, declare);
  }
};

enum class FaultType : std::uint8_t {
  kDrive,
  kOverCurrent,
  kEncoderFrozen,
  kEncoderJump,
  kFtSaturated,
  kFtNan,
  kFtFrozen,
  kFtError,
  kBoardSilent,
  // Issue 15, section 7.
  kEstopWireCut,     ///< the emergency button's wire is cut: the active-low line reads pressed
  kBrakeSlip,        ///< a joint's brake holds almost nothing: the joint sags while braked
  kPowerLoss,        ///< the board loses power for `outage`, then reboots (unhomed, new state)
  kFtUnplugged,      ///< the F/T cable is unplugged: the electronics read zeros, no status
  kMisHoming,        ///< the next homing latches a joint's offset wrong by `offset`
  kOverTemperature,  ///< extra heat in a joint's motor winding (heat_W): it overheats
  kBoardLink,        ///< the board's state datagrams are lost (`loss`) and delayed (`delay`)
  kPatientShift,     ///< the patient shifts: the skin steps by `shift` along its normal
  kPatientCough,     ///< the patient coughs: the skin rises by `cough` over `pulse`
  kFtDrift,          ///< the F/T's force offsets grow at `rate_N_s`
  kHapticJump,       ///< the doctor's haptic device's position encoder jumps by `step` (M0)
};
inline constexpr FaultType kLastFaultType = FaultType::kHapticJump;
const char* toString(FaultType f);
/// Faults of one joint (the event names it).
inline bool isJointFault(FaultType t) {
  return t == FaultType::kDrive || t == FaultType::kOverCurrent || t == FaultType::kEncoderFrozen ||
         t == FaultType::kEncoderJump || t == FaultType::kBrakeSlip || t == FaultType::kMisHoming ||
         t == FaultType::kOverTemperature;
}

/// A fault injected into the simulated hardware, from this tick on.
struct FaultEvent {
  FaultType type = FaultType::kDrive;
  int joint = -1;           ///< 0-based, for the joint faults; -1 otherwise
  double jump_rad = 0.0;    ///< kEncoderJump [rad]
  double outage_s = 0.0;    ///< kPowerLoss: how long the board is without power [s]
  double offset_rad = 0.0;  ///< kMisHoming: the error of the latched offset [rad]
  double heat_w = 0.0;      ///< kOverTemperature: extra heat in the winding [W]
  double loss = std::numeric_limits<double>::quiet_NaN();  ///< kBoardLink: fraction lost [-]
  double delay_s = 0.0;                ///< kBoardLink: latency of every state [s]
  double shift_m = 0.0;                ///< kPatientShift: the skin's step along its normal [m]
  double cough_m = 0.0;                ///< kPatientCough: the skin's peak rise [m]
  double pulse_s = 0.0;                ///< kPatientCough: the cough's length [s]
  double drift_rate = 0.0;             ///< kFtDrift: growth of each force channel's offset [N/s]
  Vector3d step_m = Vector3d::Zero();  ///< kHapticJump: the reported x_m's offset [m], M0
  /// Every type by its toString() name.
  static std::span<const Named<FaultType>> types();
  template <class A>
  void serialize(A& a) {
    using namespace event_keys;
    a.choice({.name = "type",
              .presence = Presence::kRequired,
              .what = "a fault type",
              .doc = "`drive`, `over_current`, `encoder_frozen`, `encoder_jump`, "
                     "`ft_saturated`, `ft_nan`, `ft_frozen`, `ft_error`, `board_silent`, "
                     "`estop_wire_cut`, `brake_slip`, `power_loss`, `ft_unplugged`, "
                     "`mis_homing`, `over_temperature`, `board_link`, `patient_shift`, "
                     "`patient_cough`, `ft_drift`, `haptic_jump` (required)"},
             type, types());
    // The joint of a joint's fault, the jump of encoder_jump; refused with the other types
    // (check() in scenario_timeline.cpp).
    const std::string joint_missing =
        std::string("the joint (1..7) of a ") + toString(type) + " fault";
    a.onlyIf(isJointFault(type), [&] {
      a.jointNumber({.name = "joint",
                     .presence = Presence::kRequired,
                     .missing = joint_missing.c_str(),
                     .doc = "1 … 7: required with drive, over_current, encoder_frozen, "
                            "encoder_jump, brake_slip, mis_homing, over_temperature, refused "
                            "with the others"},
                    joint);
    });
    a.onlyIf(type == FaultType::kEncoderJump, [&] {
      a.quantity({.name = "jump",
                  .dim = Dimension::kAngle,
                  .presence = Presence::kRequired,
                  .min = -kPi,
                  .max = kPi,
                  .missing = "the encoder jump (jump_deg or jump_rad)",
                  .doc = "≠ 0, required with encoder_jump and only with it"},
                 jump_rad);
    });
    a.onlyIf(type == FaultType::kPowerLoss, [&] {
      a.time({.name = "outage",
              .presence = Presence::kRequired,
              .max = kDay,
              .min_one_tick = true,
              .missing = "the power outage's length in s",
              .doc = "s, required with power_loss and only with it: the board is off that "
                     "long, then reboots"},
             outage_s);
    });
    a.onlyIf(type == FaultType::kMisHoming, [&] {
      a.quantity({.name = "offset",
                  .dim = Dimension::kAngle,
                  .presence = Presence::kRequired,
                  .min = -kPi,
                  .max = kPi,
                  .missing = "the homing error (offset_deg or offset_rad)",
                  .doc = "≠ 0, required with mis_homing and only with it: the angle the "
                         "next latched zero is off by"},
                 offset_rad);
    });
    a.onlyIf(type == FaultType::kOverTemperature, [&] {
      a.number({.name = "heat_W",
                .presence = Presence::kRequired,
                .min = 0.0,
                .max = 1e5,
                .open_min = true,
                .missing = "the extra heat in the winding in W",
                .doc = "> 0, required with over_temperature and only with it: heat on top of "
                       "the winding's I²R (a shorted turn, a seized bearing)"},
               heat_w);
    });
    a.onlyIf(type == FaultType::kBoardLink, [&] {
      a.number({.name = "loss",
                .presence = Presence::kOptional,
                .min = 0.0,
                .max = 1.0,
                .doc = "0 … 1, with board_link only: the fraction of the board's states lost "
                       "(evenly spread, deterministic)"},
               loss);
      a.time({.name = "delay",
              .presence = Presence::kOptional,
              .min = 0.0,
              .max = 0.05,
              .doc = "0 … 0.05 s, with board_link only: every state arrives that much later "
                     "(at least one of loss, delay; both 0 ends the link fault)"},
             delay_s);
    });
    a.onlyIf(type == FaultType::kPatientShift, [&] {
      a.quantity({.name = "shift",
                  .dim = Dimension::kLength,
                  .presence = Presence::kRequired,
                  .min = -0.05,
                  .max = 0.05,
                  .missing = "the patient's shift along the skin normal (shift_m, shift_mm)",
                  .doc = "≠ 0, within ±0.05 m, required with patient_shift and only with it: "
                         "the skin steps that far along its normal (up > 0) within 50 ms"},
                 shift_m);
    });
    a.onlyIf(type == FaultType::kPatientCough, [&] {
      a.quantity({.name = "cough",
                  .dim = Dimension::kLength,
                  .presence = Presence::kRequired,
                  .min = 0.0,
                  .max = 0.05,
                  .open_min = true,
                  .missing = "the cough's rise of the skin (cough_m, cough_mm)",
                  .doc = "> 0 … 0.05 m, required with patient_cough and only with it: the "
                         "skin's peak rise (a raised-cosine pulse)"},
                 cough_m);
      a.time({.name = "pulse",
              .presence = Presence::kRequired,
              .max = 10.0,
              .min_one_tick = true,
              .missing = "the cough's length in s",
              .doc = "s, required with patient_cough and only with it: the pulse's length"},
             pulse_s);
    });
    a.onlyIf(type == FaultType::kFtDrift, [&] {
      a.number({.name = "rate_N_s",
                .presence = Presence::kRequired,
                .min = 0.0,
                .max = 100.0,
                .open_min = true,
                .missing = "the drift rate in N/s",
                .doc = "> 0 … 100, required with ft_drift and only with it: each force "
                       "channel's offset grows that fast"},
               drift_rate);
    });
    a.onlyIf(type == FaultType::kHapticJump, [&] {
      a.vector3({.name = "step",
                 .dim = Dimension::kLength,
                 .presence = Presence::kRequired,
                 .min = -1.0,
                 .max = 1.0,
                 .missing = "the haptic device's position jump [dx, dy, dz] in M0",
                 .doc = "[dx, dy, dz] (M0, each within ±1 m, not all 0), required with "
                        "haptic_jump and only with it: the device's reported x_m is off by "
                        "that much from t on; needs a `master:` section (the in-process "
                        "doctor)"},
                step_m);
    });
  }
};

/// The master link goes down (both directions lose every message) for `outage_s`: the
/// doctor's side and the arm stop hearing each other. Needs a `master:` section.
struct LinkEvent {
  double outage_s = 0.0;  ///< [s]
  template <class A>
  void serialize(A& a) {
    using namespace event_keys;
    a.time({.name = "outage",
            .presence = Presence::kRequired,
            .max = kDay,
            .min_one_tick = true,
            .missing = "the outage's length in s",
            .doc = "s (required)"},
           outage_s);
  }
};

// ---- Hidden differences of the world (issue 18, the shadow twin) ------------------------

/// What a `world` event changes in the simulated world. None of it is told to the PC side
/// (nor to a shadow): it models what happened, not what the engineers believe.
enum class WorldType : std::uint8_t {
  kPayload,      ///< an extra mass rigidly attached to the probe (the F/T weighs it)
  kObstacle,     ///< a rigid box or sphere appears in the scene (S0), in a link's way
  kFriction,     ///< a joint's friction (dry and viscous) is scaled
  kEncoderSlip,  ///< a joint's encoder count slips by whole counts (the arm does not move)
};
const char* toString(WorldType t);
inline constexpr Named<WorldType> kWorldTypes[] = {{"payload", WorldType::kPayload},
                                                   {"obstacle", WorldType::kObstacle},
                                                   {"friction", WorldType::kFriction},
                                                   {"encoder_slip", WorldType::kEncoderSlip}};
enum class ObstacleShape : std::uint8_t { kBox, kSphere };
inline constexpr Named<ObstacleShape> kObstacleShapes[] = {{"box", ObstacleShape::kBox},
                                                           {"sphere", ObstacleShape::kSphere}};

/// A hidden change of the simulated world from t on (plant side only).
struct WorldEvent {
  WorldType type = WorldType::kPayload;
  double mass = 0.0;                          ///< kPayload [kg]
  Vector3d com = Vector3d(0.0, 0.0, 0.06);    ///< kPayload: its centre, F/T frame [m]
  double link = 0.0;                          ///< kObstacle: the arm link (1..7) it is for
  ObstacleShape shape = ObstacleShape::kBox;  ///< kObstacle
  Vector3d position = Vector3d::Zero();       ///< kObstacle: its centre, S0 [m]
  Vector3d half_size = Vector3d::Zero();      ///< kObstacle box: half-extents [m]
  double radius = 0.0;                        ///< kObstacle sphere [m]
  int joint = -1;                             ///< kFriction, kEncoderSlip: 0-based
  double scale = 1.0;                         ///< kFriction [-]
  double counts = 0.0;                        ///< kEncoderSlip [counts], a whole number
  int obstacle = -1;  ///< kObstacle: its geom `world_obstacle<N>` in the scene (set at load)
  template <class A>
  void serialize(A& a) {
    a.choice({.name = "type",
              .presence = Presence::kRequired,
              .what = "a world type",
              .doc = "`payload`, `obstacle`, `friction`, `encoder_slip` (required)"},
             type, std::span<const Named<WorldType>>(kWorldTypes));
    a.onlyIf(type == WorldType::kPayload, [&] {
      a.number({.name = "mass_kg",
                .presence = Presence::kRequired,
                .min = 0.0,
                .max = 5.0,
                .open_min = true,
                .missing = "the payload's mass in kg",
                .doc = "0 … 5, required with payload and only with it"},
               mass);
      a.vector3({.name = "com",
                 .dim = Dimension::kLength,
                 .min = -0.5,
                 .max = 0.5,
                 .doc = "[x, y, z] with payload only: its centre of mass in the F/T frame "
                        "(= the probe body's frame, z along the probe), default [0, 0, 0.06] "
                        "m, on the probe's axis"},
                com);
    });
    a.onlyIf(type == WorldType::kObstacle, [&] {
      a.number({.name = "link",
                .presence = Presence::kRequired,
                .min = 1.0,
                .max = 7.0,
                .missing = "the arm link (1..7) the obstacle is placed for",
                .doc = "1 … 7, required with obstacle and only with it: the link (MJCF body "
                       "`link<N>`) placed to hit it (the ground truth of the scenario)"},
               link);
      a.choice({.name = "shape", .doc = "`box` (the default) or `sphere`, with obstacle only"},
               shape, std::span<const Named<ObstacleShape>>(kObstacleShapes));
      a.vector3({.name = "position",
                 .dim = Dimension::kLength,
                 .presence = Presence::kRequired,
                 .min = -3.0,
                 .max = 3.0,
                 .missing = "the obstacle's centre [x, y, z] in S0",
                 .doc = "[x, y, z] (S0), required with obstacle: its centre"},
                position);
      a.onlyIf(shape == ObstacleShape::kBox, [&] {
        a.vector3({.name = "half_size",
                   .dim = Dimension::kLength,
                   .presence = Presence::kRequired,
                   .min = 0.001,
                   .max = 1.0,
                   .missing = "the box's half-extents [hx, hy, hz]",
                   .doc = "[hx, hy, hz] 0.001 … 1 m, required with a box"},
                  half_size);
      });
      a.onlyIf(shape == ObstacleShape::kSphere, [&] {
        a.quantity({.name = "radius",
                    .dim = Dimension::kLength,
                    .presence = Presence::kRequired,
                    .min = 0.001,
                    .max = 1.0,
                    .missing = "the sphere's radius",
                    .doc = "0.001 … 1 m, required with a sphere"},
                   radius);
      });
    });
    a.onlyIf(type == WorldType::kFriction || type == WorldType::kEncoderSlip, [&] {
      a.jointNumber({.name = "joint",
                     .presence = Presence::kRequired,
                     .missing = "the joint (1..7)",
                     .doc = "1 … 7, required with friction and encoder_slip"},
                    joint);
    });
    a.onlyIf(type == WorldType::kFriction, [&] {
      a.number({.name = "scale",
                .presence = Presence::kRequired,
                .min = 0.0,
                .max = 100.0,
                .missing = "the friction's scale factor",
                .doc = "0 … 100, required with friction and only with it: the joint's dry "
                       "(Coulomb) friction and viscous damping in the plant times this"},
               scale);
    });
    a.onlyIf(type == WorldType::kEncoderSlip, [&] {
      a.number({.name = "counts",
                .presence = Presence::kRequired,
                .min = -100000.0,
                .max = 100000.0,
                .missing = "the slip in encoder counts",
                .doc = "a whole number ≠ 0 within ±100000, required with encoder_slip and "
                       "only with it: the count the joint's encoder reads is off by that many "
                       "edges from t on (models/plant.yaml: gear × 4 × encoder_lines per "
                       "turn)"},
               counts);
    });
  }
};

// ---- The registry -------------------------------------------------------------------------

/// The PC side an event type needs (docs/scenarios.md, "PC side").
enum class EventSide : std::uint8_t {
  kEither,      ///< both PC sides
  kJointLevel,  ///< pc_side: joint_level
  kArmManager,  ///< pc_side: arm_manager (the default)
};

/// One event type, as the format knows it.
struct EventInfo {
  const char* name;  ///< `event:` in the file
  EventSide side;    ///< the PC side it needs
  bool needs_plant;  ///< acts on the simulated plant (a board behind --hal has none)
  const char* doc;   ///< what it does (the docs' table)
};

template <class E>
struct EventRow {
  using Event = E;
  EventInfo info;
};

/// One row per event type, in the order of EventAction's alternatives.
inline constexpr std::tuple kEventRegistry{
    EventRow<JointHoldEvent>{
        {"joint_hold", EventSide::kJointLevel, false, "keep the reference where it is, at rest"}},
    EventRow<JointMoveEvent>{
        {"joint_move", EventSide::kJointLevel, false,
         "move rest to rest: q(τ) = q₀ + (q₁ − q₀)(10τ³ − 15τ⁴ + 6τ⁵), τ = (t − t₀)/duration"}},
    EventRow<JointSineEvent>{
        {"joint_sine", EventSide::kJointLevel, false,
         "q(t) = c + A sin(2π f (t − t₀) + φ), dq_ff its derivative; c is the reference when "
         "the event starts (`current`), q_init (`init`), or the given center"}},
    EventRow<JointCommandEvent>{
        {"joint_command", EventSide::kJointLevel, false,
         "the joint-space command c_js. `drives_off`: drives off, brakes on. `relax`: drives "
         "off, brakes released. `hold`: the board holds where it is. `track`: follow q_sd; on "
         "entering it the reference restarts at rest from the measured angles (bumpless). "
         "`homing`: track slowly, encoder offsets latch at the home switches"}},
    EventRow<FeaturesEvent>{
        {"features", EventSide::kEither, false,
         "the board's feature flags (JointsCommand::features; with the arm manager "
         "`ArmController::setFeatures`). Both start on"}},
    EventRow<InputEvent>{
        {"input", EventSide::kEither, true,
         "the arm's digital inputs (plant side); the log shows them one tick later, as the "
         "board reads them"}},
    EventRow<RccsEvent>{
        {"rccs", EventSide::kArmManager, false,
         "an RCCS command for the decision maker, this tick; docs/decision-maker.md says what "
         "each does in which state (a command that does not apply is rejected and counted, "
         "row 28)"}},
    EventRow<ReferenceEvent>{
        {"reference", EventSide::kArmManager, false,
         "the Cartesian reference x_d, R_d of the probe tip: from the current reference to "
         "the target, rest to rest, x = x₀ + (x₁ − x₀) s, R = Exp(s φ) R₀ with s the quintic "
         "of (t − t₀)/duration (s = 1 from t₀ for a step). The current reference is the last "
         "one the scenario set, else the controller's x_d while it has one (Remote "
         "Examination), else the measured tip pose. From the first reference event on, the "
         "runner sets the reference every tick; teleoperation (Remote Examination) follows "
         "it through the 40 N cap, the admittance and the IK"}},
    EventRow<AdmittanceEvent>{
        {"admittance", EventSide::kArmManager, false,
         "admittance on or off (off: f_s is ignored and eqs (8)-(9) are the pure filter of "
         "eqs (4)-(5)), and parameters M, D, K, M_o, D_o, K_o"}},
    EventRow<PushEvent>{
        {"push", EventSide::kEither, true,
         "the assistant's hand on the probe: a force at the tip (`TissueContact::setPush`) "
         "from t, zero again after `duration`"}},
    EventRow<ToolEvent>{
        {"tool", EventSide::kEither, true,
         "the assistant mounts another probe: the simulated probe body's mass and centre of "
         "mass change (its inertia keeps its shape, scaled by mass), and with `declare` the "
         "controller is told (`ArmController::setNextTool`), so that `TOOL_CHANGE_DONE` "
         "applies it; `declare: false` shows what a wrong tool model does"}},
    EventRow<FaultEvent>{
        {"fault", EventSide::kEither, true,
         "a hardware fault from t on: a drive reports a fault or trips on over-current (and "
         "stops driving), an encoder freezes (and reports it) or jumps, the F/T saturates, "
         "delivers NaN, stops delivering (frozen), or reports an error; `board_silent`: the "
         "board stops answering (read() returns no new data and hides its state from the PC "
         "side) while it still receives the PC's commands and the plant keeps stepping. "
         "Issue 15: `estop_wire_cut`: the emergency button's active-low line reads pressed; "
         "`brake_slip`: the joint's brake holds 2 % of its torque; `power_loss`: the board is "
         "off for `outage` (drives off, spring brakes on, no state), then reboots unhomed; "
         "`ft_unplugged`: the F/T reads zeros; `mis_homing`: the next homing latch of the "
         "joint is off by `offset`; `over_temperature`: `heat_W` more in the joint's winding; "
         "`board_link`: the board's states are lost (`loss`) and delayed (`delay`) from t on; "
         "`patient_shift`, `patient_cough`: the patient moves beyond breathing; `ft_drift`: the "
         "F/T's force offsets grow at `rate_N_s`; `haptic_jump`: the doctor's haptic device's "
         "position encoder jumps by `step` (M0), the simulated doctor's master only "
         "(docs/decision-maker.md, faults)"}},
    EventRow<LinkEvent>{
        {"link", EventSide::kArmManager, false,
         "the master link goes down in both directions for that long: every message is lost "
         "(counted in summary.json's link counters); needs a `master:` section. Shorter than "
         "`monitoring.master_timeout_ticks` the arm holds the last reference; longer, "
         "monitoring reports `master_silent` (scenarios/teleop_link_loss.yaml)"}},
    EventRow<WorldEvent>{
        {"world", EventSide::kEither, true,
         "a hidden change of the simulated world from t on (issue 18), told to neither the PC "
         "side nor a shadow: `payload` adds a mass rigidly to the probe (below the F/T, which "
         "weighs it); `obstacle` places a rigid box or sphere (pre-declared in the scene of "
         "a scenario that has one, parked out of reach until t) where a link hits it; "
         "`friction` scales the joint's dry friction and damping in the plant; "
         "`encoder_slip` shifts the joint's encoder count (the arm does not move)"}},
};

namespace detail {
template <class T>
struct VariantOfRows;
template <class... E>
struct VariantOfRows<std::tuple<EventRow<E>...>> {
  using type = std::variant<E...>;
};
}  // namespace detail

/// An event of the timeline: one of the registry's structs.
using EventAction = detail::VariantOfRows<std::remove_cv_t<decltype(kEventRegistry)>>::type;
inline constexpr std::size_t kNumEventTypes = std::variant_size_v<EventAction>;

/// The registry's rows, indexed like EventAction's alternatives.
inline constexpr std::array<EventInfo, kNumEventTypes> kEventInfos = std::apply(
    [](auto... row) { return std::array<EventInfo, sizeof...(row)>{row.info...}; }, kEventRegistry);

inline const EventInfo& eventInfo(const EventAction& a) {
  return kEventInfos[a.index()];
}
inline const char* eventName(const EventAction& a) {
  return eventInfo(a).name;
}
/// Events that need the simulated plant (a real board has no PlantSide).
inline bool needsPlant(const EventAction& a) {
  return eventInfo(a).needs_plant;
}
/// The index of the event type `name` in the registry, -1 when there is none.
int findEventType(std::string_view name);
/// A default event of the registry's type `index`.
EventAction makeEvent(std::size_t index);

}  // namespace remedi::scenarios
