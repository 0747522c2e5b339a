// loadScenario(): the top level of the format, the initial condition, and the helpers the
// other scenario*.cpp files share.
#include <cctype>
#include <cmath>
#include <filesystem>
#include <numbers>

#include "remedi/scenarios/arm_params_yaml.hpp"
#include "remedi/scenarios/scenario_parse.hpp"
#include "remedi/scenarios/yaml_util.hpp"

namespace remedi::scenarios {

const char* toString(InitialCondition c) {
  switch (c) {
    case InitialCondition::kQInitHomedEnabled:
      return "q_init_homed_enabled";
    case InitialCondition::kQInitHomedOff:
      return "q_init_homed_off";
    case InitialCondition::kPowerOff:
      return "power_off";
  }
  return "?";
}

const char* toString(PcSide p) {
  return p == PcSide::kJointLevel ? "joint_level" : "arm_manager";
}

const char* toString(FaultType f) {
  switch (f) {
    case FaultType::kDrive:
      return "drive";
    case FaultType::kOverCurrent:
      return "over_current";
    case FaultType::kEncoderFrozen:
      return "encoder_frozen";
    case FaultType::kEncoderJump:
      return "encoder_jump";
    case FaultType::kFtSaturated:
      return "ft_saturated";
    case FaultType::kFtNan:
      return "ft_nan";
    case FaultType::kFtFrozen:
      return "ft_frozen";
    case FaultType::kFtError:
      return "ft_error";
    case FaultType::kBoardSilent:
      return "board_silent";
    case FaultType::kEstopWireCut:
      return "estop_wire_cut";
    case FaultType::kBrakeSlip:
      return "brake_slip";
    case FaultType::kPowerLoss:
      return "power_loss";
    case FaultType::kFtUnplugged:
      return "ft_unplugged";
    case FaultType::kMisHoming:
      return "mis_homing";
    case FaultType::kOverTemperature:
      return "over_temperature";
    case FaultType::kBoardLink:
      return "board_link";
    case FaultType::kPatientShift:
      return "patient_shift";
    case FaultType::kPatientCough:
      return "patient_cough";
    case FaultType::kFtDrift:
      return "ft_drift";
    case FaultType::kHapticJump:
      return "haptic_jump";
  }
  return "?";
}

namespace detail {

int countJoints(JointMask m) {
  int n = 0;
  for (int j = 0; j < kNumJoints; ++j) n += (m >> j) & 1;
  return n;
}

JointMask parseJoints(const MapReader& r, const std::string& key) {
  if (!r.has(key)) return kAllJoints;
  const YAML::Node n = r.get(key);
  const std::string expected =
      "'all', a joint number 1..7, or a list of joint numbers in ascending order";
  if (n.IsScalar() && n.Scalar() == "all") return kAllJoints;
  auto joint = [&](const YAML::Node& e, const std::string& k) {
    const double v =
        readScalarNumber(r.source(), e, k, 1, kNumJoints, unitsOf(Dimension::kNone)[0]);
    if (v != std::floor(v)) r.source().fail(e, k, expected, describe(e));
    return static_cast<int>(v);
  };
  if (n.IsScalar()) return static_cast<JointMask>(1u << (joint(n, r.keyPath(key)) - 1));
  if (!n.IsSequence() || n.size() == 0) r.source().fail(n, r.keyPath(key), expected, describe(n));
  JointMask m = 0;
  int last = 0;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string k = r.keyPath(key) + "[" + std::to_string(i) + "]";
    const int j = joint(n[i], k);
    if (j <= last)
      r.source().fail(n[i], k, expected,
                      "joint " + std::to_string(j) + " after joint " + std::to_string(last));
    last = j;
    m = static_cast<JointMask>(m | (1u << (j - 1)));
  }
  return m;
}

double readTime(const MapReader& r, const std::string& key, double min, double max,
                std::int64_t& tick) {
  if (!r.has(key)) r.failMissing(key, "a time in s");
  const double t = readScalarNumber(r.source(), r.get(key), r.keyPath(key), min, max,
                                    unitsOf(Dimension::kTime)[0]);
  const double ticks = t / kTickSeconds;
  if (std::abs(ticks - std::round(ticks)) > 1e-6) {
    r.fail(key, "a time in s on the 1 ms grid of the 1 kHz tick", describe(r.get(key)));
  }
  tick = std::llround(ticks);
  return static_cast<double>(tick) * kTickSeconds;
}

double readTimeOr(const MapReader& r, const std::string& key, double fallback, double min,
                  double max, std::int64_t& tick) {
  if (r.has(key)) return readTime(r, key, min, max, tick);
  tick = std::llround(fallback / kTickSeconds);
  return fallback;
}

Unit unitOfKey(const std::string& key) {
  const auto us = key.rfind('_');
  if (us != std::string::npos) {
    const std::string suffix = key.substr(us + 1);
    for (Dimension d : {Dimension::kAngle, Dimension::kLength, Dimension::kForce,
                        Dimension::kTorque, Dimension::kTime}) {
      for (const Unit& u : unitsOf(d)) {
        if (suffix == u.suffix) return u;
      }
    }
  }
  return unitsOf(Dimension::kNone)[0];
}

void checkJointLimits(const MapReader& r, const std::string& base, const Vector7d& q,
                      JointMask joints, const RobotModel& model) {
  const std::string key = r.quantityKey(base);
  const Unit u = unitOfKey(key);
  const YAML::Node n = r.node()[key];
  int k = 0;  // index in the list: one value per selected joint
  for (int j = 0; j < kNumJoints; ++j) {
    if (!(joints & (1u << j))) continue;
    const auto& lim = model.limits()[j];
    const YAML::Node e = n.IsSequence() ? n[k] : n;
    const std::string path =
        n.IsSequence() ? r.keyPath(key) + "[" + std::to_string(k) + "]" : r.keyPath(key);
    if (q[j] < lim.lower || q[j] > lim.upper) {
      r.source().fail(e, path,
                      "a value within joint " + std::to_string(j + 1) + "'s limits [" +
                          formatNumber(lim.lower / u.to_si) + ", " +
                          formatNumber(lim.upper / u.to_si) + "] " + u.suffix,
                      describe(e));
    }
    ++k;
  }
}

std::vector<KeyDoc> topLevelKeys() {
  std::vector<KeyDoc> out = {
      {"name", nullptr, "string of `A-Z a-z 0-9 _ - .`", "the file name without `.yaml`",
       "names the default output folder `renders/<name>/`"},
      {"description", nullptr, "string", "`\"\"`", "free text"},
      {"seed", nullptr, "whole number 0 … 2⁶⁴−1", "1",
       "seeds the simulated sensors' noise and the encoders' power-up counts; `--seed N` "
       "overrides it"},
      {"duration", nullptr, "s, 0.001 … 86400", "required", "the run covers t = 0 … duration"},
      {"log", nullptr, "mapping", "`{decimate: 1}`",
       "`decimate`: write every n-th tick to log.csv (1 … 10⁶); `--decimate N` overrides it"},
      {"pc_side", nullptr, "`arm_manager` or `joint_level`", "`arm_manager`",
       "what runs on the PC side of the seam, below"},
      {"initial", nullptr, "name or mapping", "`q_init_homed_enabled`",
       "the initial condition, below"},
      {"initial_state", nullptr, "a decision maker state", "from `initial`",
       "`arm_manager` only: the state to start in, below"},
  };
  for (const KeyDoc& k : parameterSectionKeys()) out.push_back(k);
  out.push_back({"master", nullptr, "mapping", "none",
                 "the doctor on the haptic master: hand, pedal, channel, setpoint method "
                 "(below); `arm_manager` only"});
  out.push_back({"timeline", nullptr, "list of events", "`[]`", "in time order"});
  out.push_back({"expect", nullptr, "list of expectations", "`[]`", "judged at the end"});
  return out;
}

}  // namespace detail

namespace {

bool validName(const std::string& s) {
  if (s.empty() || s == "." || s == "..") return false;
  for (char c : s) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) {
      return false;
    }
  }
  return true;
}

// The default angles of a condition: q_park for an arm manager that powers on (the arm
// rests in its parking support), q_init otherwise.
Vector7d defaultPose(const Scenario& sc) {
  return sc.pc_side == PcSide::kArmManager && sc.initial == InitialCondition::kPowerOff ? sc.q_park
                                                                                        : sc.q_init;
}

void parseInitial(const Source& src, const YAML::Node& node, Scenario& sc) {
  sc.initial = InitialCondition::kQInitHomedEnabled;
  sc.q0 = defaultPose(sc);
  if (!node.IsDefined() || node.IsNull()) return;
  // yaml-cpp nodes are references: reset() rebinds, operator= would overwrite `node`.
  YAML::Node map;
  map.reset(node);
  if (node.IsScalar()) {  // shorthand: initial: power_off
    map.reset(YAML::Node(YAML::NodeType::Map));
    map["condition"] = node;
  }
  const MapReader r(src, map, "initial", {"condition", "q@angle"});
  const std::string c =
      r.has("condition")
          ? r.choice("condition", {"q_init_homed_enabled", "q_init_homed_off", "power_off"})
          : "q_init_homed_enabled";
  if (c == "q_init_homed_off") sc.initial = InitialCondition::kQInitHomedOff;
  if (c == "power_off") sc.initial = InitialCondition::kPowerOff;
  sc.q0 = defaultPose(sc);
  if (r.has("q")) {
    const auto q = r.quantities("q", kNumJoints, -2 * std::numbers::pi, 2 * std::numbers::pi);
    if (!r.node()[r.quantityKey("q")].IsSequence()) {
      r.fail(r.quantityKey("q"), "a list of 7 joint angles",
             describe(r.node()[r.quantityKey("q")]));
    }
    for (int i = 0; i < kNumJoints; ++i) sc.q0[i] = q[i];
    detail::checkJointLimits(r, "q", sc.q0, kAllJoints, *sc.model);
  }
}

// The decision maker's state at t = 0: from the condition, or `initial_state:`.
void parseInitialState(const MapReader& top, Scenario& sc) {
  const bool homed = sc.initial != InitialCondition::kPowerOff;
  sc.initial_state =
      sc.initial == InitialCondition::kQInitHomedEnabled ? ArmState::kHoldPose : ArmState::kStartup;
  if (!top.has("initial_state")) return;
  const YAML::Node n = top.get("initial_state");
  if (sc.pc_side != PcSide::kArmManager) {
    top.fail("initial_state",
             "no initial_state with pc_side: joint_level (it names a state of "
             "the decision maker)",
             describe(n));
  }
  std::string names;
  for (int i = 0; i < kNumArmStates; ++i) {
    const auto s = static_cast<ArmState>(i);
    const bool unhomed_ok =
        s == ArmState::kStartup || s == ArmState::kWaitForArmUnsecure || s == ArmState::kHoming;
    if (!homed && !unhomed_ok) continue;
    names += (names.empty() ? "" : ", ") + std::string(stateName(s));
    if (n.IsScalar() && n.Scalar() == stateName(s)) {
      sc.initial_state = s;
      return;
    }
  }
  top.fail("initial_state",
           std::string("a decision maker state") +
               (homed ? "" : " an unhomed arm can be in (initial: power_off)") + ": " + names,
           describe(n));
}

}  // namespace

Scenario loadScenario(const std::string& path, const LoadOptions& options) {
  YAML::Node doc = loadYamlFile(path);
  Source src(path);
  if (doc.IsNull())
    doc.reset(YAML::Node(YAML::NodeType::Map));  // an empty file: say what is missing
  if (doc.IsMap()) {
    for (const auto& s : options.sets) detail::applySet(doc, s, src);
    if (options.seed) {
      detail::applySet(doc, "seed=" + std::to_string(*options.seed), src,
                       "--seed " + std::to_string(*options.seed));
    }
    if (options.decimate) {
      detail::applySet(doc, "log.decimate=" + std::to_string(*options.decimate), src,
                       "--decimate " + std::to_string(*options.decimate));
    }
  }
  const MapReader top(src, doc, "", specsOf(detail::topLevelKeys()));
  Scenario sc;
  sc.source = path;
  sc.root = options.root;
  sc.name = top.stringOr("name", std::filesystem::path(path).stem().string());
  if (!validName(sc.name)) {
    top.fail("name", "a name of letters, digits, '_', '-' and '.' (it names the output folder)",
             "'" + sc.name + "'");
  }
  sc.description = top.stringOr("description", "");
  sc.seed = top.has("seed") ? top.unsignedInt("seed", UINT64_MAX) : 1;
  if (!top.has("duration")) top.failMissing("duration", "the scenario's length in s");
  sc.duration_s = detail::readTime(top, "duration", kTickSeconds, 86400.0, sc.ticks);
  if (top.has("log")) {
    const MapReader log(src, top.get("log"), "log", {"decimate"});
    if (log.has("decimate")) sc.decimate = static_cast<int>(log.unsignedInt("decimate", 1000000));
    if (sc.decimate < 1) log.fail("decimate", "a whole number >= 1", describe(log.get("decimate")));
  }

  sc.urdf_path = options.root + "/models/remedi_arm.urdf";
  sc.scene_path = options.root + "/models/remedi_scene.xml";
  sc.model = std::make_shared<const RobotModel>(RobotModel::fromUrdfFile(sc.urdf_path));
  const ArmParams arm = loadArmParams(options.root + "/models/arm_params.yaml", *sc.model);
  sc.q_init = arm.q_init;
  sc.q_park = arm.q_park;
  if (top.has("pc_side")) {
    sc.pc_side = top.choice("pc_side", {"arm_manager", "joint_level"}) == std::string("joint_level")
                     ? PcSide::kJointLevel
                     : PcSide::kArmManager;
  }
  parseInitial(src, top.get("initial"), sc);
  parseInitialState(top, sc);
  detail::resolveParameters(src, top, sc);
  sc.master = detail::parseMaster(src, top.get("master"));
  if (sc.master.enabled && sc.pc_side != PcSide::kArmManager) {
    top.fail("master",
             "no master with pc_side: joint_level (teleoperation runs through the "
             "arm manager)",
             "a master section");
  }
  // Each direction of the channel draws from its own stream of the scenario's seed.
  sc.master.channel.forward.seed = 2 * sc.seed + 1;
  sc.master.channel.backward.seed = 2 * sc.seed + 2;
  sc.timeline = detail::parseTimeline(src, top.get("timeline"), sc);
  sc.expectations = detail::parseExpectations(src, top.get("expect"), sc);
  return sc;
}

}  // namespace remedi::scenarios
