// The PC side of a run with pc_side: joint_level, an engineering bench mode that bypasses
// the arm manager: it turns the timeline's joint events into the JointsCommand of every
// tick (joint references with their velocity feed-forward, the joint-space command, the
// feature flags). The default PC side is the arm manager (runner_arm.hpp).
#pragma once

#include <array>
#include <cstdint>

#include "remedi/hal/joints_controller.hpp"
#include "remedi/scenarios/runner_state.hpp"
#include "remedi/scenarios/scenario.hpp"

namespace remedi::scenarios {

class JointLevelDriver {
 public:
  /// The command before the first tick: Track at q0 for q_init_homed_enabled, drives off
  /// otherwise; features::kDefault.
  void start(const Scenario& sc);

  // Events at tick k (the reference continues from where it is at that tick).
  void apply(const JointHoldEvent& e, std::int64_t k);
  void apply(const JointMoveEvent& e, std::int64_t k);
  void apply(const JointSineEvent& e, std::int64_t k);
  void apply(const JointCommandEvent& e, std::int64_t k, const hal::JointsState& state);
  void apply(const FeaturesEvent& e);

  /// This tick's command from the state just read. Allocation-free.
  void command(std::int64_t k, const hal::JointsState& state, hal::JointsCommand& cmd);

  /// The log's state column.
  const char* stateName() const { return kJointLevelState; }
  JointSpaceCommand mode() const { return mode_; }

 private:
  // One joint's reference from tick k0 on.
  struct Segment {
    enum class Kind : std::uint8_t { kHold, kMove, kSine } kind = Kind::kHold;
    std::int64_t k0 = 0;
    double q0 = 0.0;        // hold value, move start, or sine center [rad]
    double q1 = 0.0;        // move target [rad]
    double duration = 1.0;  // move [s]
    double amplitude = 0.0, omega = 0.0, phase = 0.0;  // sine [rad], [rad/s], [rad]
    void eval(std::int64_t k, double& q, double& dq) const;
  };
  double current(int joint, std::int64_t k) const;
  bool tracking() const {
    return mode_ == JointSpaceCommand::kTrack || mode_ == JointSpaceCommand::kHoming;
  }

  std::array<Segment, kNumJoints> seg_{};
  JointSpaceCommand mode_ = JointSpaceCommand::kDrivesOff;
  std::uint8_t features_ = features::kDefault;
};

}  // namespace remedi::scenarios
