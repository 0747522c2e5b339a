#include <catch2/catch.hpp>

#include <map>
#include <vector>

#include "remedi/controller/decision_maker.hpp"

using namespace remedi;
using C = RccsCommand;
using S = ArmState;

namespace {

DecisionInputs healthy() {
  DecisionInputs in;
  in.startup_done = true;
  return in;
}

// Drives a fresh decision maker into `target` through documented transitions.
DecisionMaker reach(S target) {
  DecisionMaker dm;
  auto step = [&](DecisionInputs in) { dm.step(in); };
  auto cmd = [&](C c, bool homed, bool secured) {
    DecisionInputs in = healthy();
    in.command = c;
    in.homing_done = homed;
    in.arm_secured = secured;
    step(in);
  };
  switch (target) {
    case S::kStartup:
      break;
    case S::kWaitForArmUnsecure:
      cmd(C::kStartup, false, true);
      break;
    case S::kHoming:
      cmd(C::kStartup, false, false);
      break;
    case S::kRestMode:
      cmd(C::kStartup, true, true);
      break;
    case S::kGoToInitPose:
      cmd(C::kStartup, true, false);
      break;
    case S::kShutdown:
      cmd(C::kShutdown, false, false);
      break;
    case S::kFailure:
      cmd(C::kFailure, false, false);
      break;
    default: {
      cmd(C::kStartup, true, false);
      DecisionInputs done = healthy();
      done.homing_done = true;
      done.motion_done = true;
      step(done);  // -> HoldPose
      const std::map<S, C> from_hold = {{S::kHandLead, C::kHandLead},
                                        {S::kToolChange, C::kToolChange},
                                        {S::kRemoteExamination, C::kRemoteExamination},
                                        {S::kParking, C::kParking}};
      if (target != S::kHoldPose) cmd(from_hold.at(target), true, false);
    }
  }
  REQUIRE(dm.state() == target);
  return dm;
}

struct Row {
  int row;
  S from;
  C command;
  bool homed, secured, button, fault, motion_done;
  S to;
};

// docs/decision-maker.md, one line per row (homed, secured, button, fault, motion_done).
const std::vector<Row> kTable = {
    {1, S::kHoldPose, C::kNone, true, false, true, false, false, S::kFailure},
    {1, S::kStartup, C::kNone, false, false, true, false, false, S::kFailure},
    {1, S::kShutdown, C::kNone, false, false, true, false, false, S::kFailure},
    {2, S::kRemoteExamination, C::kNone, true, false, false, true, false, S::kFailure},
    {2, S::kHoming, C::kNone, false, false, false, true, false, S::kFailure},
    {3, S::kParking, C::kFailure, true, false, false, false, false, S::kFailure},
    {4, S::kHoldPose, C::kShutdown, true, false, false, false, false, S::kShutdown},
    {4, S::kStartup, C::kShutdown, false, false, false, false, false, S::kShutdown},
    {5, S::kStartup, C::kStartup, false, true, false, false, false, S::kWaitForArmUnsecure},
    {6, S::kStartup, C::kStartup, false, false, false, false, false, S::kHoming},
    {7, S::kStartup, C::kStartup, true, true, false, false, false, S::kRestMode},
    {8, S::kStartup, C::kStartup, true, false, false, false, false, S::kGoToInitPose},
    {9, S::kWaitForArmUnsecure, C::kNone, false, false, false, false, false, S::kHoming},
    {10, S::kHoming, C::kNone, false, true, false, false, false, S::kWaitForArmUnsecure},
    {11, S::kHoming, C::kNone, true, false, false, false, false, S::kGoToInitPose},
    {12, S::kGoToInitPose, C::kNone, true, false, false, false, true, S::kHoldPose},
    {13, S::kHoldPose, C::kHandLead, true, false, false, false, false, S::kHandLead},
    {14, S::kHoldPose, C::kToolChange, true, false, false, false, false, S::kToolChange},
    {15, S::kHoldPose, C::kRemoteExamination, true, false, false, false, false,
     S::kRemoteExamination},
    {16, S::kHoldPose, C::kParking, true, false, false, false, false, S::kParking},
    {17, S::kHoldPose, C::kGoToInitPose, true, false, false, false, false, S::kGoToInitPose},
    {18, S::kHandLead, C::kHold, true, false, false, false, false, S::kHoldPose},
    {19, S::kToolChange, C::kToolChangeDone, true, false, false, false, false, S::kHoldPose},
    {20, S::kToolChange, C::kHold, true, false, false, false, false, S::kHoldPose},
    {21, S::kRemoteExamination, C::kHold, true, false, false, false, false, S::kHoldPose},
    {22, S::kRemoteExamination, C::kParking, true, false, false, false, false, S::kParking},
    {23, S::kParking, C::kNone, true, true, false, false, true, S::kRestMode},
    {24, S::kParking, C::kHold, true, false, false, false, false, S::kHoldPose},
    {25, S::kRestMode, C::kGoToInitPose, true, false, false, false, false, S::kGoToInitPose},
    {27, S::kFailure, C::kReset, false, false, false, false, false, S::kStartup},
};

}  // namespace

TEST_CASE("Every row of the transition table fires as documented") {
  for (const Row& r : kTable) {
    DecisionMaker dm = reach(r.from);
    DecisionInputs in = healthy();
    in.command = r.command;
    in.homing_done = r.homed;
    in.arm_secured = r.secured;
    in.emergency_button = r.button;
    in.fault = r.fault;
    in.motion_done = r.motion_done;
    const DecisionOutputs& out = dm.step(in);
    INFO("row " << r.row << ": " << stateName(r.from) << " + " << toString(r.command));
    CHECK(out.state == r.to);
    CHECK(out.row == r.row);
    CHECK(out.entered);
    CHECK_FALSE(out.command_rejected);
  }
}

TEST_CASE("Only TOOL_CHANGE_DONE completes a tool change (a named output, not a row number)") {
  // Every row of the table: tool_changed is set by row 19 alone, for that one tick.
  for (const Row& r : kTable) {
    DecisionMaker dm = reach(r.from);
    DecisionInputs in = healthy();
    in.command = r.command;
    in.homing_done = r.homed;
    in.arm_secured = r.secured;
    in.emergency_button = r.button;
    in.fault = r.fault;
    in.motion_done = r.motion_done;
    INFO("row " << r.row);
    CHECK(dm.step(in).tool_changed ==
          (r.from == S::kToolChange && r.command == C::kToolChangeDone));
    in.command = C::kNone;
    CHECK_FALSE(dm.step(in).tool_changed);
  }
}

TEST_CASE("Row 26: Shutdown holds until the arm is at rest, then drives off for good") {
  DecisionMaker dm = reach(S::kHoldPose);
  DecisionInputs in = healthy();
  in.homing_done = true;
  in.command = C::kShutdown;
  CHECK(dm.step(in).c_js == JointSpaceCommand::kTrack);  // still moving: hold
  in.command = C::kNone;
  in.motion_done = true;
  const DecisionOutputs& out = dm.step(in);
  CHECK(out.row == 26);
  CHECK(out.state == S::kShutdown);
  CHECK(out.c_js == JointSpaceCommand::kDrivesOff);
  for (int c = 1; c < kNumRccsCommands; ++c) {
    if (static_cast<C>(c) == C::kFailure) continue;
    in.command = static_cast<C>(c);
    CHECK(dm.step(in).state == S::kShutdown);
  }
}

TEST_CASE("Guards: the conditions that keep a transition from firing") {
  SECTION("STARTUP before the low-level components are up is rejected") {
    DecisionMaker dm;
    DecisionInputs in;
    in.command = C::kStartup;
    in.startup_done = false;
    CHECK(dm.step(in).state == S::kStartup);
    CHECK(dm.outputs().command_rejected);
  }
  SECTION("Parking waits for ArmSecured before Rest Mode") {
    DecisionMaker dm = reach(S::kParking);
    DecisionInputs in = healthy();
    in.homing_done = true;
    in.motion_done = true;
    in.arm_secured = false;
    for (int k = 0; k < 100; ++k) CHECK(dm.step(in).state == S::kParking);
    in.arm_secured = true;
    CHECK(dm.step(in).state == S::kRestMode);
  }
  SECTION("Rest Mode refuses GOTO_INIT_POSE while the arm is secured") {
    DecisionMaker dm = reach(S::kRestMode);
    DecisionInputs in = healthy();
    in.homing_done = true;
    in.arm_secured = true;
    in.command = C::kGoToInitPose;
    CHECK(dm.step(in).state == S::kRestMode);
    CHECK(dm.outputs().command_rejected);
  }
  SECTION("Failure is never left by itself, nor by RESET while the button is pressed") {
    DecisionMaker dm = reach(S::kHoldPose);
    DecisionInputs in = healthy();
    in.homing_done = true;
    in.emergency_button = true;
    CHECK(dm.step(in).state == S::kFailure);
    in.emergency_button = false;
    for (int k = 0; k < 1000; ++k) CHECK(dm.step(in).state == S::kFailure);
    in.emergency_button = true;
    in.command = C::kReset;
    CHECK(dm.step(in).state == S::kFailure);
    CHECK(dm.outputs().command_rejected);
    in.emergency_button = false;
    in.fault = true;
    CHECK(dm.step(in).state == S::kFailure);
    in.fault = false;
    CHECK(dm.step(in).state == S::kStartup);
  }
}

TEST_CASE("Row 28: commands that do not apply are rejected and change nothing") {
  // The commands each state accepts (rows 3-27); every other one is rejected.
  const std::map<S, std::vector<C>> accepted = {
      {S::kStartup, {C::kStartup, C::kShutdown, C::kFailure}},
      {S::kWaitForArmUnsecure, {C::kShutdown, C::kFailure}},
      {S::kHoming, {C::kShutdown, C::kFailure}},
      {S::kRestMode, {C::kGoToInitPose, C::kShutdown, C::kFailure}},
      {S::kGoToInitPose, {C::kShutdown, C::kFailure}},
      {S::kHoldPose,
       {C::kHandLead, C::kToolChange, C::kRemoteExamination, C::kParking, C::kGoToInitPose,
        C::kShutdown, C::kFailure}},
      {S::kHandLead, {C::kHold, C::kShutdown, C::kFailure}},
      {S::kToolChange, {C::kToolChangeDone, C::kHold, C::kShutdown, C::kFailure}},
      {S::kRemoteExamination, {C::kHold, C::kParking, C::kShutdown, C::kFailure}},
      {S::kParking, {C::kHold, C::kShutdown, C::kFailure}},
      {S::kShutdown, {C::kFailure}},
      {S::kFailure, {C::kReset}},
  };
  for (const auto& [state, ok] : accepted) {
    for (int c = 1; c < kNumRccsCommands; ++c) {
      const C command = static_cast<C>(c);
      if (std::find(ok.begin(), ok.end(), command) != ok.end()) continue;
      DecisionMaker dm = reach(state);
      DecisionInputs in = healthy();
      // Signals that keep the state where it is (no automatic transition).
      in.homing_done = state != S::kHoming;
      in.arm_secured = state == S::kWaitForArmUnsecure || state == S::kRestMode;
      in.motion_done = false;
      INFO(stateName(state) << " + " << toString(command));
      in.command = command;
      const DecisionOutputs& out = dm.step(in);
      CHECK(out.state == state);
      CHECK(out.command_rejected);
      CHECK(dm.rejectedCommands() == 1);
      CHECK(dm.lastRejected() == command);
      CHECK(dm.lastRejectedState() == state);
    }
  }
}

TEST_CASE("Row 28: a command refused in the tick a fault wins is reported in the old state") {
  DecisionMaker dm = reach(S::kRemoteExamination);
  DecisionInputs in = healthy();
  in.fault = true;            // row 2 fires this tick ...
  in.command = C::kHandLead;  // ... and HAND_LEAD applies neither here nor there
  const DecisionOutputs& out = dm.step(in);
  CHECK(out.state == S::kFailure);
  CHECK(out.command_rejected);
  CHECK(dm.lastRejected() == C::kHandLead);
  CHECK(dm.lastRejectedState() == S::kRemoteExamination);
}

TEST_CASE("Each state's c_ts and c_js") {
  using J = JointSpaceCommand;
  using T = TaskSpaceMode;
  const std::map<S, std::pair<T, J>> modes = {
      {S::kStartup, {T::kNone, J::kDrivesOff}},
      {S::kWaitForArmUnsecure, {T::kNone, J::kDrivesOff}},
      {S::kHoming, {T::kHoming, J::kHoming}},
      {S::kRestMode, {T::kNone, J::kDrivesOff}},
      {S::kGoToInitPose, {T::kJointTrajectory, J::kTrack}},
      {S::kHoldPose, {T::kHold, J::kTrack}},
      {S::kHandLead, {T::kHandLead, J::kTrack}},
      {S::kToolChange, {T::kHold, J::kTrack}},
      {S::kRemoteExamination, {T::kTeleoperation, J::kTrack}},
      {S::kParking, {T::kJointTrajectory, J::kTrack}},
      {S::kFailure, {T::kNone, J::kDrivesOff}},
  };
  for (const auto& [state, m] : modes) {
    const DecisionMaker dm = reach(state);
    INFO(stateName(state));
    CHECK(dm.outputs().c_ts == m.first);
    CHECK(dm.outputs().c_js == m.second);
  }
}

TEST_CASE("State names are the log's, and RCCS commands parse back") {
  CHECK(std::string(stateName(S::kWaitForArmUnsecure)) == "Active.WaitForArmUnsecure");
  CHECK(std::string(stateName(S::kRemoteExamination)) == "Active.RemoteExamination");
  CHECK(std::string(stateName(S::kFailure)) == "Failure");
  for (int c = 1; c < kNumRccsCommands; ++c) {
    C parsed = C::kNone;
    REQUIRE(parseRccsCommand(toString(static_cast<C>(c)), parsed));
    CHECK(parsed == static_cast<C>(c));
  }
  C parsed;
  CHECK_FALSE(parseRccsCommand("PARK", parsed));
}
