// Issue 18's hidden differences on the plant side (runner_world.hpp).
#include "remedi/scenarios/runner_world.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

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

}  // namespace remedi::scenarios
