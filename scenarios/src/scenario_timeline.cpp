// timeline: the scenario's timed events. The registry (scenario_events.hpp) names each type
// and its PC side; its struct's serialize() lists its keys, which EventReader below reads
// (and KeyLister turns into MapReader's unknown-key check). The rules that tie an event's
// keys together are its check() (after its fields) and precheck() (before them) overloads.
// Which PC side may run which event is checked after every event's own keys.
#include <cmath>
#include <limits>
#include <numbers>

#include "remedi/scenarios/scenario_parse.hpp"
#include "remedi/scenarios/yaml_util.hpp"

namespace remedi::scenarios::detail {
namespace {

constexpr double kPi = std::numbers::pi;

// Values per selected joint into a Vector7d indexed by joint (0 for the others).
Vector7d perJoint(const MapReader& r, const std::string& base, JointMask joints, double min,
                  double max) {
  Vector7d out = Vector7d::Zero();
  if (!r.has(base)) return out;
  const auto values = r.quantities(base, static_cast<std::size_t>(countJoints(joints)), min, max);
  std::size_t k = 0;
  for (int j = 0; j < kNumJoints; ++j) {
    if (joints & (1u << j)) out[j] = values[k++];
  }
  return out;
}

Vector7d perJointPlain(const MapReader& r, const std::string& key, JointMask joints, double min,
                       double max) {
  // frequency_hz has its unit in its name: read it as a dimensionless quantity list.
  Vector7d out = Vector7d::Zero();
  const YAML::Node n = r.get(key);
  const auto count = static_cast<std::size_t>(countJoints(joints));
  const std::string expected = "one number or a list of " + std::to_string(count) + " numbers";
  if (!n.IsDefined()) r.failMissing(key, expected);
  std::vector<double> values;
  const Unit none = unitsOf(Dimension::kNone)[0];
  if (n.IsScalar()) {
    values.assign(count, readScalarNumber(r.source(), n, r.keyPath(key), min, max, none));
  } else if (n.IsSequence() && n.size() == count) {
    for (std::size_t i = 0; i < count; ++i) {
      values.push_back(readScalarNumber(
          r.source(), n[i], r.keyPath(key) + "[" + std::to_string(i) + "]", min, max, none));
    }
  } else {
    r.source().fail(n, r.keyPath(key), expected, describe(n));
  }
  std::size_t k = 0;
  for (int j = 0; j < kNumJoints; ++j) {
    if (joints & (1u << j)) out[j] = values[k++];
  }
  return out;
}

// A list of exactly 3 numbers in a unit of the key, each within [min, max] (SI).
Vector3d vector3(const MapReader& r, const std::string& base, double min, double max) {
  const std::string key = r.quantityKey(base);
  const YAML::Node n = r.node()[key];
  if (!n.IsSequence() || n.size() != 3) r.fail(key, "a list of 3 numbers [x, y, z]", describe(n));
  const auto v = r.quantities(base, 3, min, max);
  return Vector3d(v[0], v[1], v[2]);
}

// The key a missing quantity is reported under: "q_<unit>", or "force_N" when its
// dimension has one unit only.
std::string missingKey(const Key& k) {
  if (k.dim == Dimension::kNone || k.dim == Dimension::kTime) return k.name;
  const auto units = unitsOf(k.dim);
  return std::string(k.name) + "_" + (units.size() == 1 ? units[0].suffix : "<unit>");
}

// Reads the fields a struct's serialize() declares from one mapping, checked by `r`.
class EventReader {
 public:
  explicit EventReader(const MapReader& r) : r_(r) {}

  void joints(const Key& k, JointMask& m) {
    present_ = r_.has(k.name);
    m = parseJoints(r_, k.name);
  }
  void perJoint(const Key& k, Vector7d& v, JointMask joints) {
    present_ = r_.has(k.name);
    if (k.dim == Dimension::kNone) {  // the unit in the name: frequency_hz
      if (present_ || k.presence == Presence::kRequired) {
        v = perJointPlain(r_, k.name, joints, k.min, k.max);
      }
      return;
    }
    requireIfNeeded(k);
    v = detail::perJoint(r_, k.name, joints, k.min, k.max);
  }
  void boolean(const Key& k, bool& b) {
    if (!present(k)) return;
    b = r_.boolean(k.name);
  }
  void flag(const Key& k, std::int8_t& f) {
    if (!present(k)) return;
    f = static_cast<std::int8_t>(r_.boolean(k.name));
  }
  void number(const Key& k, double& v) {
    if (!present(k)) return;
    v = r_.number(k.name, min(k), k.max);
    if (k.open_min && !(v > min(k))) {
      r_.fail(k.name,
              k.max >= 1e6
                  ? "a number > " + formatNumber(min(k))
                  : "a number in (" + formatNumber(min(k)) + ", " + formatNumber(k.max) + "]",
              describe(r_.get(k.name)));
    }
  }
  void time(const Key& k, double& v) {
    if (!present(k)) return;
    std::int64_t ticks = 0;
    v = readTime(r_, k.name, min(k), k.max, ticks);
  }
  void quantity(const Key& k, double& v) {
    if (!present(k)) return;
    v = r_.quantity(k.name, min(k), k.max);
  }
  void jointNumber(const Key& k, int& joint) {
    if (!present(k)) return;
    const double j = r_.number(k.name, 1, kNumJoints);
    if (j != std::floor(j)) r_.fail(k.name, "a joint number 1..7", describe(r_.get(k.name)));
    joint = static_cast<int>(j) - 1;
  }
  void vector3(const Key& k, Vector3d& v) {
    if (!present(k)) return;
    v = detail::vector3(r_, k.name, min(k), k.max);
  }
  void quaternion(const Key& k, Eigen::Quaterniond& q) {
    if (!present(k)) return;
    const YAML::Node n = r_.get(k.name);
    const std::string expected = k.what;
    if (!n.IsSequence() || n.size() != 4) r_.fail(k.name, expected, describe(n));
    double c[4];
    const Unit none = unitsOf(Dimension::kNone)[0];
    for (std::size_t i = 0; i < 4; ++i) {
      c[i] = readScalarNumber(r_.source(), n[i], r_.keyPath(k.name) + "[" + std::to_string(i) + "]",
                              -1.0, 1.0, none);
    }
    q = Eigen::Quaterniond(c[0], c[1], c[2], c[3]);
    const double norm = q.norm();
    if (std::abs(norm - 1.0) > 1e-3) {
      r_.fail(k.name, expected + " (norm 1 within 0.001)", "a norm of " + formatNumber(norm));
    }
    q.normalize();
  }
  template <class T>
  void choice(const Key& k, T& v, std::span<const Named<T>> choices) {
    std::string names;
    for (const auto& c : choices) names += (names.empty() ? "" : ", ") + std::string(c.name);
    const std::string expected =
        k.what ? std::string(k.what) + ": one of " + names : "one of: " + names;
    present_ = r_.has(k.name);
    if (!present_) {
      if (k.presence == Presence::kRequired) r_.failMissing(k.name, expected);
      return;
    }
    const YAML::Node n = r_.get(k.name);
    for (const auto& c : choices) {
      if (n.IsScalar() && n.Scalar() == c.name) {
        v = c.value;
        return;
      }
    }
    r_.fail(k.name, expected, describe(n));
  }
  // A field that is there selects `mode`.
  template <class M, class F>
  void when(M& mode, M value, F&& fields) {
    present_ = false;
    fields();
    if (present_) mode = value;
  }
  template <class F>
  void writtenIf(bool, F&& fields) {
    fields();
  }
  template <class F>
  void onlyIf(bool cond, F&& fields) {
    if (cond) fields();
  }
  void exclusive(const char* key, const char* other, const char* expected) const {
    if (r_.has(key) && r_.has(other)) r_.fail(r_.quantityKey(key), expected, "both");
  }

 private:
  double min(const Key& k) const { return k.min_one_tick ? kTickSeconds : k.min; }
  void requireIfNeeded(const Key& k) const {
    if (k.presence == Presence::kRequired && !r_.has(k.name)) {
      r_.failMissing(missingKey(k), k.missing ? k.missing : "a value");
    }
  }
  // Whether the key is there; a missing required key is an error.
  bool present(const Key& k) {
    requireIfNeeded(k);
    present_ = r_.has(k.name);
    return present_;
  }

  const MapReader& r_;
  bool present_ = false;  // the last field was in the file
};

// What the parser knows at an event: its keys, the scenario, and the joint-space command in
// force (motion events need Track or Homing to mean anything).
struct EventContext {
  const MapReader& r;
  const Scenario& sc;
  JointSpaceCommand& mode;
  const char* name;  // the event type
};

// "a, b and/or c" of a struct's keys, as the "at least one" rules name them.
template <class E>
std::string keyNames(const char* sep) {
  std::string out;
  for (const Key& k : keysOf<E>()) out += (out.empty() ? "" : sep) + keyDisplay(k);
  return out;
}

void requireMotionMode(const EventContext& c) {
  if (c.sc.pc_side != PcSide::kJointLevel) return;  // rejected as a whole after the timeline
  if (c.mode == JointSpaceCommand::kTrack || c.mode == JointSpaceCommand::kHoming) return;
  c.r.fail("event",
           "a joint_command event with mode track (or homing) before " + std::string(c.name) +
               " (the board ignores q_sd otherwise)",
           "joint command '" + std::string(toString(c.mode)) + "' in force");
}

// ---- the rules between an event's keys: precheck() before its fields, check() after ----

template <class E>
void precheck(E&, const EventContext&) {}
template <class E>
void check(E&, const EventContext&) {}

void precheck(JointHoldEvent&, const EventContext& c) {
  requireMotionMode(c);
}

void precheck(JointMoveEvent&, const EventContext& c) {
  requireMotionMode(c);
}
void check(JointMoveEvent& e, const EventContext& c) {
  if (!e.relative) checkJointLimits(c.r, "q", e.q, e.joints, *c.sc.model);
}

void precheck(JointSineEvent&, const EventContext& c) {
  requireMotionMode(c);
}
void check(JointSineEvent& e, const EventContext& c) {
  const MapReader& r = c.r;
  if (!e.around_current && !r.has("center")) e.center = c.sc.q_init;  // around: init
  if (e.around_current) return;
  // Both extremes of the sinusoid must be reachable.
  for (int sign : {-1, 1}) {
    const Vector7d q = e.center + sign * e.amplitude;
    for (int j = 0; j < kNumJoints; ++j) {
      const auto& lim = c.sc.model->limits()[j];
      if ((e.joints & (1u << j)) && (q[j] < lim.lower || q[j] > lim.upper)) {
        r.fail(r.has("center") ? r.quantityKey("center") : r.quantityKey("amplitude"),
               "a sinusoid within joint " + std::to_string(j + 1) + "'s limits [" +
                   formatNumber(lim.lower) + ", " + formatNumber(lim.upper) + "] rad",
               "an extreme at " + formatNumber(q[j]) + " rad");
      }
    }
  }
}

void check(JointCommandEvent& e, const EventContext& c) {
  c.mode = e.mode;
}

void check(FeaturesEvent& e, const EventContext& c) {
  if (e.friction_compensation < 0 && e.gravity_compensation < 0) {
    c.r.failMissing("friction_compensation", keyNames<FeaturesEvent>(" and/or "));
  }
}

void check(InputEvent& e, const EventContext& c) {
  if (e.arm_secured < 0 && e.emergency_button < 0) {
    c.r.failMissing("arm_secured", keyNames<InputEvent>(" and/or "));
  }
}

void precheck(ReferenceEvent&, const EventContext& c) {
  const MapReader& r = c.r;
  if (!r.has("position") && !r.has("offset") && !r.has("rotation") && !r.has("orientation")) {
    r.failMissing("position_<unit>",
                  "at least one of position_<unit>, offset_<unit>, rotation_<unit>, orientation");
  }
}
void check(ReferenceEvent& e, const EventContext& c) {
  if (e.rotation_mode == ReferenceEvent::Rotation::kRelative && e.rotation.norm() > kPi) {
    c.r.fail(c.r.quantityKey("rotation"), "a rotation vector of at most 180 deg",
             "one of " + formatNumber(e.rotation.norm() * 180.0 / kPi) + " deg");
  }
}

void check(AdmittanceEvent& e, const EventContext& c) {
  bool any = e.enabled >= 0;
  for (double v : {e.mass, e.damping, e.stiffness, e.inertia_o, e.damping_o, e.stiffness_o}) {
    any = any || !std::isnan(v);
  }
  if (!any) c.r.failMissing("enabled", "at least one of " + keyNames<AdmittanceEvent>(", "));
}

void check(FaultEvent& e, const EventContext& c) {
  const MapReader& r = c.r;
  const std::string type = toString(e.type);
  if (!isJointFault(e.type) && r.has("joint")) {
    r.fail("joint", "no joint for a " + type + " fault", describe(r.get("joint")));
  }
  if (e.type == FaultType::kEncoderJump) {
    if (e.jump_rad == 0.0) r.fail(r.quantityKey("jump"), "a jump other than 0", "0");
  } else if (r.has("jump")) {
    r.fail(r.quantityKey("jump"), "jump_<unit> only with type: encoder_jump",
           describe(r.node()[r.quantityKey("jump")]));
  }
  // The keys of the issue-15 types, each only with its own type.
  struct Owned {
    const char* key;
    bool quantity;
    FaultType owner;
  };
  static constexpr Owned kOwned[] = {
      {"outage", false, FaultType::kPowerLoss},       {"offset", true, FaultType::kMisHoming},
      {"heat_W", false, FaultType::kOverTemperature}, {"loss", false, FaultType::kBoardLink},
      {"delay", false, FaultType::kBoardLink},        {"shift", true, FaultType::kPatientShift},
      {"cough", true, FaultType::kPatientCough},      {"pulse", false, FaultType::kPatientCough},
      {"rate_N_s", false, FaultType::kFtDrift},       {"step", true, FaultType::kHapticJump},
  };
  for (const Owned& o : kOwned) {
    if (e.type == o.owner || !r.has(o.key)) continue;
    const std::string key = o.quantity ? r.quantityKey(o.key) : std::string(o.key);
    r.fail(key, key + " only with type: " + toString(o.owner), describe(r.node()[key]));
  }
  if (e.type == FaultType::kMisHoming && e.offset_rad == 0.0) {
    r.fail(r.quantityKey("offset"), "an offset other than 0", "0");
  }
  if (e.type == FaultType::kPatientShift && e.shift_m == 0.0) {
    r.fail(r.quantityKey("shift"), "a shift other than 0", "0");
  }
  if (e.type == FaultType::kHapticJump) {
    if (e.step_m.isZero(0.0))
      r.fail(r.quantityKey("step"), "a step other than [0, 0, 0]", "[0, 0, 0]");
    if (!c.sc.master.enabled) {
      r.fail("type", "a scenario with a master: section (haptic_jump is the doctor's device's)",
             "'haptic_jump' without one");
    }
  }
  if (e.type == FaultType::kBoardLink && !r.has("loss") && !r.has("delay")) {
    c.r.failMissing("loss", "at least one of loss, delay (both 0 ends the link fault)");
  }
}

void check(WorldEvent& e, const EventContext& c) {
  const MapReader& r = c.r;
  // The keys of each type, only with it (KeyLister lists them all for the unknown-key check).
  struct Owned {
    const char* key;
    bool quantity;
    bool (*owns)(const WorldEvent&);
    const char* owner;
  };
  static constexpr Owned kOwned[] = {
      {"mass_kg", false, [](const WorldEvent& w) { return w.type == WorldType::kPayload; },
       "type: payload"},
      {"com", true, [](const WorldEvent& w) { return w.type == WorldType::kPayload; },
       "type: payload"},
      {"link", false, [](const WorldEvent& w) { return w.type == WorldType::kObstacle; },
       "type: obstacle"},
      {"shape", false, [](const WorldEvent& w) { return w.type == WorldType::kObstacle; },
       "type: obstacle"},
      {"position", true, [](const WorldEvent& w) { return w.type == WorldType::kObstacle; },
       "type: obstacle"},
      {"half_size", true,
       [](const WorldEvent& w) {
         return w.type == WorldType::kObstacle && w.shape == ObstacleShape::kBox;
       },
       "type: obstacle, shape: box"},
      {"radius", true,
       [](const WorldEvent& w) {
         return w.type == WorldType::kObstacle && w.shape == ObstacleShape::kSphere;
       },
       "type: obstacle, shape: sphere"},
      {"joint", false,
       [](const WorldEvent& w) {
         return w.type == WorldType::kFriction || w.type == WorldType::kEncoderSlip;
       },
       "type: friction or encoder_slip"},
      {"scale", false, [](const WorldEvent& w) { return w.type == WorldType::kFriction; },
       "type: friction"},
      {"counts", false, [](const WorldEvent& w) { return w.type == WorldType::kEncoderSlip; },
       "type: encoder_slip"},
  };
  for (const Owned& o : kOwned) {
    if (o.owns(e) || !r.has(o.key)) continue;
    const std::string key = o.quantity ? r.quantityKey(o.key) : std::string(o.key);
    r.fail(key, key + " only with " + o.owner, describe(r.node()[key]));
  }
  if (e.type == WorldType::kObstacle && e.link != std::floor(e.link)) {
    r.fail("link", "a link number 1..7", describe(r.get("link")));
  }
  if (e.type == WorldType::kEncoderSlip && (e.counts != std::floor(e.counts) || e.counts == 0.0)) {
    r.fail("counts", "a whole number of counts other than 0", describe(r.get("counts")));
  }
}

void precheck(LinkEvent&, const EventContext& c) {
  if (!c.sc.master.enabled) {
    c.r.fail("event", "a scenario with a master: section (the link is the master's)",
             "'link' without one");
  }
}

std::string eventTypeList(bool (*keep)(const EventInfo&) = nullptr) {
  std::string out;
  for (const EventInfo& e : kEventInfos) {
    if (!keep || keep(e)) out += (out.empty() ? "" : ", ") + std::string(e.name);
  }
  return out;
}

}  // namespace

std::vector<TimedEvent> parseTimeline(const Source& src, const YAML::Node& node,
                                      const Scenario& sc) {
  std::vector<TimedEvent> out;
  if (!node.IsDefined() || node.IsNull()) return out;
  if (!node.IsSequence()) src.fail(node, "timeline", "a list of events", describe(node));
  // The first event the PC side cannot run; reported after every event's own checks.
  YAML::Node misfit;
  bool have_misfit = false;
  std::string misfit_path;
  EventSide misfit_side = EventSide::kEither;
  const char* misfit_type = "";
  JointSpaceCommand mode = sc.initial == InitialCondition::kQInitHomedEnabled
                               ? JointSpaceCommand::kTrack
                               : JointSpaceCommand::kDrivesOff;
  double last_t = 0.0;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string path = "timeline[" + std::to_string(i) + "]";
    const YAML::Node e = node[i];
    const YAML::Node type_node = e.IsMap() ? e["event"] : YAML::Node();
    if (!type_node.IsDefined()) {
      const MapReader r(src, e, path, {"t", "event"});  // names a non-mapping or an unknown key
      r.failMissing("event", "an event type: one of " + eventTypeList());
    }
    const int type = type_node.IsScalar() ? findEventType(type_node.Scalar()) : -1;
    if (type < 0) {
      src.fail(type_node, path + ".event", "an event type: one of " + eventTypeList(),
               describe(type_node));
    }
    const EventInfo& info = kEventInfos[static_cast<std::size_t>(type)];
    TimedEvent te;
    te.action = makeEvent(static_cast<std::size_t>(type));
    std::visit(
        [&](auto& event) {
          KeyLister keys;
          event.serialize(keys);
          const MapReader r(src, e, path, keys.specs({"t", "event"}));
          // t once the keys are known to be right for the type.
          if (!r.has("t")) r.failMissing("t", "the event's time in s");
          const double t = readScalarNumber(src, r.get("t"), r.keyPath("t"), 0.0,
                                            std::numeric_limits<double>::infinity(),
                                            unitsOf(Dimension::kTime)[0]);
          if (t > sc.duration_s) {
            r.fail("t",
                   "a time within the scenario's duration [0, " + formatNumber(sc.duration_s) +
                       "] s (an event after the end never happens)",
                   describe(r.get("t")));
          }
          te.t = readTime(r, "t", 0.0, sc.duration_s, te.tick);
          if (te.t < last_t) {
            r.fail(
                "t",
                "events in time order: t >= " + formatNumber(last_t) + " s (the previous event's)",
                describe(r.get("t")));
          }
          last_t = te.t;
          const EventContext context{r, sc, mode, info.name};
          precheck(event, context);
          EventReader reader(r);
          event.serialize(reader);
          check(event, context);
        },
        te.action);
    const bool fits = info.side == EventSide::kEither ||
                      (info.side == EventSide::kJointLevel) == (sc.pc_side == PcSide::kJointLevel);
    if (!have_misfit && !fits) {
      misfit.reset(type_node);
      have_misfit = true;
      misfit_path = path + ".event";
      misfit_side = info.side;
      misfit_type = info.name;
    }
    te.line = e.Mark().line >= 0 ? e.Mark().line + 1 : 0;
    out.push_back(te);
  }
  // Each obstacle has its own geom in the scene built for the scenario (world_obstacle<N>).
  int obstacles = 0;
  for (TimedEvent& te : out) {
    if (auto* w = std::get_if<WorldEvent>(&te.action); w && w->type == WorldType::kObstacle) {
      w->obstacle = obstacles++;
    }
  }
  if (have_misfit) {
    const std::string arm_manager =
        eventTypeList([](const EventInfo& e) { return e.side != EventSide::kJointLevel; });
    const std::string joint_level =
        eventTypeList([](const EventInfo& e) { return e.side != EventSide::kArmManager; });
    src.fail(misfit, misfit_path,
             misfit_side == EventSide::kJointLevel
                 ? "an event the arm manager runs (pc_side: arm_manager, the default): " +
                       arm_manager + "; joint events need pc_side: joint_level"
                 : "an event of pc_side: joint_level: " + joint_level + "; " + misfit_type +
                       " needs pc_side: arm_manager",
             "'" + std::string(misfit_type) + "'");
  }
  return out;
}

}  // namespace remedi::scenarios::detail
