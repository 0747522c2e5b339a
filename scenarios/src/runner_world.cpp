// Issue 18's hidden differences on the plant side (runner_world.hpp).
#include "remedi/scenarios/runner_world.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "remedi/scenarios/yaml_util.hpp"

namespace remedi::scenarios {
namespace {

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string vec(const Vector3d& v) {
  return num(v.x()) + " " + num(v.y()) + " " + num(v.z());
}

}  // namespace

Vector3d obstacleParking(int obstacle) {
  return Vector3d(0.0, 0.0, -20.0 - 2.0 * obstacle);
}

std::string obstacleSceneXml(const Scenario& sc) {
  std::string geoms;
  for (const TimedEvent& te : sc.timeline) {
    const auto* w = std::get_if<WorldEvent>(&te.action);
    if (!w || w->type != WorldType::kObstacle) continue;
    const bool box = w->shape == ObstacleShape::kBox;
    geoms += "    <geom name=\"world_obstacle" + std::to_string(w->obstacle) +
             "\" class=\"env\" type=\"" + (box ? "box" : "sphere") + "\" size=\"" +
             (box ? vec(w->half_size) : num(w->radius)) + "\" pos=\"" +
             vec(obstacleParking(w->obstacle)) + "\" rgba=\"0.85 0.35 0.15 1\"/>\n";
  }
  if (geoms.empty()) return "";
  std::ifstream in(sc.scene_path);
  std::stringstream text;
  text << in.rdbuf();
  std::string xml = text.str();
  const std::size_t at = xml.rfind("</worldbody>");
  if (!in || at == std::string::npos) {
    throw sim::PlantError(sc.scene_path +
                          ": expected a scene with a <worldbody> for the "
                          "obstacles, got none");
  }
  xml.insert(at, "    <!-- issue 18: the scenario's obstacles, parked until their event -->\n" +
                     geoms + "  ");
  // Links 1 and 2 are kept out of the collision stage because nothing of the scene can reach
  // them (class arm_unreachable, contype 0); an obstacle can, so here they collide like the
  // other links (class arm).
  const std::string unreachable = "class=\"arm_unreachable\" ";
  for (std::size_t p = xml.find(unreachable); p != std::string::npos; p = xml.find(unreachable)) {
    xml.erase(p, unreachable.size());
  }
  return xml;
}

sim::Plant makeScenePlant(const Scenario& sc) {
  const std::string xml = obstacleSceneXml(sc);
  if (xml.empty()) return sim::Plant(sc.scene_path);
  return sim::Plant::fromXmlString(xml, sc.scene_path);
}

WorldSide::WorldSide(sim::SimJointsController& board) : board_(board) {
  const sim::Plant& plant = board_.plant();
  probe_body_ = plant.id(mjOBJ_BODY, "probe");
  const mjModel* m = plant.model();
  mass0_ = m->body_mass[probe_body_];
  for (int i = 0; i < 3; ++i) inertia0_[i] = m->body_inertia[3 * probe_body_ + i];
  tool_mass_ = mass0_;
  for (int i = 0; i < 3; ++i) tool_com_[i] = m->body_ipos[3 * probe_body_ + i];
  tool_inertia_ = inertia0_;
  for (int k = 0;; ++k) {
    const int g = mj_name2id(m, mjOBJ_GEOM, ("world_obstacle" + std::to_string(k)).c_str());
    if (g < 0) break;
    obstacle_geoms_.push_back(g);
  }
}

void WorldSide::setTool(double mass, const Vector3d& com_ft) {
  // The probe body's frame is the F/T frame (models/remedi_scene.xml). The scenario format
  // bounds mass and com (tool event), so this never throws inside the tick.
  tool_mass_ = mass;
  tool_com_ = com_ft;
  for (int i = 0; i < 3; ++i) tool_inertia_[i] = inertia0_[i] * mass / mass0_;
  if (payload_mass_ == 0.0) {
    board_.plant().setBodyInertia(probe_body_, mass, com_ft, tool_inertia_);
    return;
  }
  updateProbe();
}

void WorldSide::updateProbe() {
  // The probe and its payloads (point masses) as one rigid body: the mass, the centre of
  // mass, and the moments about the new centre along the probe's principal axes (the
  // parallel-axis terms of each part; the products of inertia an off-axis payload adds are
  // left out: the F/T's static reading, which the shadow compares, depends on the mass and
  // the centre only).
  const double mass = tool_mass_ + payload_mass_;
  const Vector3d com = (tool_mass_ * tool_com_ + payload_moment_) / mass;
  // sum m |c_i - com|^2 per axis, for the tool and the payloads together.
  Vector3d second = tool_mass_ * (tool_com_ - com).cwiseAbs2();
  second +=
      payload_second_ - 2.0 * payload_moment_.cwiseProduct(com) + payload_mass_ * com.cwiseAbs2();
  Vector3d inertia;
  for (int i = 0; i < 3; ++i) {
    inertia[i] = tool_inertia_[i] + second.sum() - second[i];
  }
  board_.plant().setBodyInertia(probe_body_, mass, com, inertia);
}

void WorldSide::apply(const WorldEvent& e) {
  switch (e.type) {
    case WorldType::kPayload:
      payload_mass_ += e.mass;
      payload_moment_ += e.mass * e.com;
      payload_second_ += e.mass * e.com.cwiseAbs2();
      updateProbe();
      break;
    case WorldType::kObstacle:
      if (e.obstacle >= 0 && e.obstacle < static_cast<int>(obstacle_geoms_.size())) {
        board_.plant().placeWorldGeom(obstacle_geoms_[static_cast<std::size_t>(e.obstacle)],
                                      e.position);
      }
      break;
    case WorldType::kFriction:
      board_.plant().setFrictionScale(e.joint, e.scale);
      break;
    case WorldType::kEncoderSlip:
      board_.injectEncoderSlip(e.joint, static_cast<std::int64_t>(std::llround(e.counts)));
      break;
  }
}

bool injectBoardFault(const FaultEvent& f, sim::SimJointsController& board,
                      sim::TissueContact& tissue) {
  switch (f.type) {
    case FaultType::kDrive:
      board.injectDriveFault(f.joint, sim::DriveFault::kDriveError);
      return true;
    case FaultType::kOverCurrent:
      board.injectDriveFault(f.joint, sim::DriveFault::kOverCurrent);
      return true;
    case FaultType::kEncoderFrozen:
      board.injectEncoderFault(f.joint, sim::EncoderFault::kFrozen);
      return true;
    case FaultType::kEncoderJump:
      board.injectEncoderFault(f.joint, sim::EncoderFault::kJump, f.jump_rad);
      return true;
    case FaultType::kFtSaturated:
      board.injectFtFault(sim::FtFault::kSaturated);
      return true;
    case FaultType::kFtNan:
      board.injectFtFault(sim::FtFault::kNaN);
      return true;
    case FaultType::kFtFrozen:
      board.injectFtFault(sim::FtFault::kFrozen);
      return true;
    case FaultType::kFtError:
      board.injectFtFault(sim::FtFault::kError);
      return true;
    case FaultType::kEstopWireCut:
      board.cutEstopWire();
      return true;
    case FaultType::kBrakeSlip:
      board.injectBrakeSlip(f.joint);
      return true;
    case FaultType::kFtUnplugged:
      board.injectFtFault(sim::FtFault::kUnplugged);
      return true;
    case FaultType::kMisHoming:
      board.injectMisHoming(f.joint, f.offset_rad);
      return true;
    case FaultType::kOverTemperature:
      board.injectHeat(f.joint, f.heat_w);
      return true;
    case FaultType::kPatientShift:
      tissue.shift(board.plant().time(), f.shift_m);
      return true;
    case FaultType::kPatientCough:
      tissue.cough(board.plant().time(), f.cough_m, f.pulse_s);
      return true;
    case FaultType::kFtDrift:
      board.injectFtDrift(f.drift_rate);
      return true;
    case FaultType::kBoardSilent:
    case FaultType::kBoardLink:
    case FaultType::kPowerLoss:
    case FaultType::kHapticJump:
      break;
  }
  return false;
}

std::string boardRefusal(const Scenario& sc) {
  for (std::size_t i = 0; i < sc.timeline.size(); ++i) {
    const TimedEvent& e = sc.timeline[i];
    const auto* f = std::get_if<FaultEvent>(&e.action);
    if (!f || (f->type != FaultType::kBoardSilent && f->type != FaultType::kBoardLink &&
               f->type != FaultType::kPowerLoss)) {
      continue;
    }
    return sc.source + (e.line > 0 ? ":" + std::to_string(e.line) : "") + ": timeline[" +
           std::to_string(i) +
           "].type: expected a fault the emulated board runs (the link's board_silent and "
           "board_link, and power_loss, are the in-process run's; behind --hal use `remedi "
           "emulate --withhold-states`), got '" +
           toString(f->type) + "' at t = " + formatNumber(e.t) + " s";
  }
  return "";
}

BoardTimeline::BoardTimeline(const Scenario& sc, sim::SimJointsController& board,
                             sim::TissueContact& tissue)
    : sc_(sc), board_(board), tissue_(tissue), world_(board) {
  const std::string refusal = boardRefusal(sc);
  if (!refusal.empty()) throw InputError(refusal);
}

struct BoardTimeline::Visitor {
  BoardTimeline& b;
  std::int64_t tick;
  bool operator()(const InputEvent& e) {
    if (e.arm_secured >= 0) {
      b.board_.setDigitalInput(digital_inputs::kArmSecured, e.arm_secured > 0);
    }
    if (e.emergency_button >= 0) {
      b.board_.setDigitalInput(digital_inputs::kEmergencyButton, e.emergency_button > 0);
    }
    return true;
  }
  bool operator()(const PushEvent& e) {
    b.tissue_.setPush(e.force);
    b.push_end_ = e.duration_s > 0.0 ? tick + std::llround(e.duration_s / kTickSeconds) : -1;
    return true;
  }
  bool operator()(const ToolEvent& e) {
    b.world_.setTool(e.mass, e.com);
    return true;
  }
  bool operator()(const FaultEvent& e) { return injectBoardFault(e, b.board_, b.tissue_); }
  bool operator()(const WorldEvent& e) {
    b.world_.apply(e);
    return true;
  }
  template <class E>
  bool operator()(const E&) {
    return false;  // the PC side's
  }
};

void BoardTimeline::beforePeriod(std::int64_t tick) {
  // The in-process order of ScenarioRun::applyDueEvents(): the assistant lets go, then the
  // events due, in file order.
  if (push_end_ >= 0 && push_end_ <= tick) {
    tissue_.setPush(Vector3d::Zero());
    push_end_ = -1;
  }
  const auto& timeline = sc_.timeline;
  while (next_ < timeline.size() && timeline[next_].tick <= tick) {
    if (std::visit(Visitor{*this, tick}, timeline[next_].action)) ++applied_;
    ++next_;
  }
}

}  // namespace remedi::scenarios
