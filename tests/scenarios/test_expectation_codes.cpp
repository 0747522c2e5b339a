// The names an expectation compares with (a state, a fault, a per-joint signal) are resolved
// when the file is read: to the codes the log row carries beside its text (stateCode(),
// faultCode()) and to columns, so that a tick compares numbers and no strings.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "remedi/scenarios/expectation.hpp"
#include "remedi/scenarios/scenario.hpp"

using namespace remedi;
using namespace remedi::scenarios;
namespace fs = std::filesystem;

namespace {

Scenario load(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / ("remedi_codes_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / name) << text;
  LoadOptions opt;
  opt.root = REMEDI_TEST_ROOT;
  return loadScenario((dir / name).string(), opt);
}

Fault fault(FaultCode code, int joint) {
  Fault f;
  f.code = code;
  f.joint = joint;
  return f;
}

}  // namespace

TEST_CASE("State and fault names are resolved to codes when the file is read") {
  const Scenario sc = load("codes.yaml", R"yaml(duration: 1
expect:
  - {signal: state, stat: visits, equals: Failure}
  - {signal: fault, stat: never, equals: "drive_fault:j3"}
  - {signal: fault, stat: always, equals: ""}
  - {signal: fault, stat: visits, equals: ft_frozen}
  - {signal: state, stat: in_order, equals: [Active.HoldPose, Active.Parking]}
  - {signal: state, equals: Failure, stat: latency, since: {signal: fault, equals: ft_frozen}, within: 0.1}
  - {signal: qd, joints: [2, 5], stat: max, below_rad: 1}
  - {signal: following_error, joints: 7, stat: max, below_rad: 1}
)yaml");
  const auto& e = sc.expectations;
  REQUIRE(e.size() == 8);
  CHECK(e[0].text_code == stateCode(ArmState::kFailure));
  CHECK(e[1].text_code == faultCode(FaultCode::kDriveFault, 2));
  CHECK(e[1].text_code != faultCode(FaultCode::kDriveFault, -1));  // the joint counts
  CHECK(e[2].text_code == kNoFaultCode);
  CHECK(e[3].text_code == faultCode(FaultCode::kFtFrozen, -1));
  CHECK(e[4].sequence_codes ==
        std::vector<int>{stateCode(ArmState::kHoldPose), stateCode(ArmState::kParking)});
  CHECK(e[5].since.text_code == faultCode(FaultCode::kFtFrozen, -1));
  CHECK(e[6].ref.kind == SignalRef::Kind::kColumn);
  CHECK(e[6].ref.a == col::kQd);
  CHECK(e[7].ref.kind == SignalRef::Kind::kFollowing);
  CHECK(e[7].ref.a == col::kQ);

  const Scenario jl = load("codes_jl.yaml", R"yaml(duration: 1
pc_side: joint_level
expect:
  - {signal: state, stat: always, equals: JointLevel}
)yaml");
  CHECK(jl.expectations[0].text_code == kJointLevelStateCode);
}

TEST_CASE("A row's codes and its text agree, and the checker reads the codes") {
  LogRow row;
  row.setState(ArmState::kHandLead);
  CHECK(std::string(row.state) == stateName(ArmState::kHandLead));
  CHECK(row.state_code == stateCode(ArmState::kHandLead));
  row.setJointLevelState();
  CHECK(std::string(row.state) == "JointLevel");
  CHECK(row.state_code == kJointLevelStateCode);
  row.setFault(fault(FaultCode::kOverCurrent, 4));
  CHECK(std::string(row.fault.data()) == "over_current:j5");
  CHECK(row.fault_code == faultCode(FaultCode::kOverCurrent, 4));
  row.setFault(Fault{});
  CHECK(std::string(row.fault.data()).empty());
  CHECK(row.fault_code == kNoFaultCode);

  // Every fault code and joint has its own code (none is kNoFaultCode).
  std::set<int> seen{kNoFaultCode};
  for (int c = 1; c < kNumFaultCodes; ++c) {
    for (int j = -1; j < kNumJoints; ++j) {
      CHECK(seen.insert(faultCode(fault(static_cast<FaultCode>(c), j))).second);
    }
  }

  // The checker judges the codes: a row whose text says otherwise is judged by its code.
  const Scenario sc = load("judge.yaml", R"yaml(duration: 0.005
expect:
  - {signal: state, stat: always, equals: Active.HoldPose}
  - {signal: fault, stat: visits, equals: "encoder_jump:j1"}
)yaml");
  ExpectationChecker checker(sc.expectations);
  for (int k = 0; k <= 5; ++k) {
    LogRow r;
    r.setState(ArmState::kHoldPose);
    r.setFault("a text the checker does not read",
               k == 3 ? faultCode(FaultCode::kEncoderJump, 0) : kNoFaultCode);
    checker.update(k, r);
  }
  const auto results = checker.results();
  CHECK(results[0].passed);
  CHECK(results[1].passed);
  CHECK(results[1].value == Approx(0.003));
}
