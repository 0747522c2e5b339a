// Issue 18's hidden differences, on the plant side: the scene built for a scenario (with a
// parked geom per obstacle event) and what a `world` event does to the simulated world. Used
// by the in-process run (runner.cpp's SimPlantSide) and by `remedi emulate --scenario`
// (the board side of a run behind --hal), so both apply them the same way.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "remedi/scenarios/scenario.hpp"
#include "remedi/sim/plant.hpp"
#include "remedi/sim/sim_joints_controller.hpp"
#include "remedi/sim/tissue.hpp"

namespace remedi::scenarios {

/// Where an obstacle waits before its event: out of every link's reach (a world geom never
/// collides with the floor or another world geom), below the floor.
Vector3d obstacleParking(int obstacle);

/// The MJCF text of the scenario's scene: models/remedi_scene.xml, plus one geom
/// `world_obstacle<N>` per obstacle event (class env: it collides with the arm and the
/// probe; links 1 and 2, kept out of the collision stage in the plain scene, collide too),
/// parked at obstacleParking(N) until its event. Empty when the scenario has no
/// obstacle (the scene file is loaded as it is, so other runs do not change).
std::string obstacleSceneXml(const Scenario& sc);
/// The plant of the scenario (the scene file, or obstacleSceneXml() when it has obstacles).
sim::Plant makeScenePlant(const Scenario& sc);

/// What a `world` event does, and the probe's mass properties that tool and payload events
/// leave (a payload adds to the probe a tool event mounted). Allocation-free after
/// construction; nothing throws in apply().
class WorldSide {
 public:
  explicit WorldSide(sim::SimJointsController& board);
  /// The assistant mounts another probe (tool event): mass [kg], centre of mass in the F/T
  /// frame [m]; its inertia keeps the MJCF probe's shape, scaled by mass. Payloads stay on.
  void setTool(double mass, const Vector3d& com_ft);
  /// A world event, now.
  void apply(const WorldEvent& e);
  /// The payload's total mass so far [kg].
  double payloadMass() const { return payload_mass_; }

 private:
  void updateProbe();

  sim::SimJointsController& board_;
  int probe_body_ = -1;
  double mass0_ = 1.0;
  Vector3d inertia0_ = Vector3d::Zero();
  double tool_mass_ = 0.0;
  Vector3d tool_com_ = Vector3d::Zero();
  Vector3d tool_inertia_ = Vector3d::Zero();
  double payload_mass_ = 0.0;
  Vector3d payload_moment_ = Vector3d::Zero();  // sum m_i c_i [kg m]
  Vector3d payload_second_ = Vector3d::Zero();  // sum m_i c_i^2 per axis [kg m^2]
  std::vector<int> obstacle_geoms_;
};

/// A plant or board fault (fault event) on the simulated board, as the in-process run
/// injects it; false (nothing done) for the faults that are not the board's or the plant's:
/// the link's (board_silent, board_link: the in-process run's SilenceableBoard), power_loss
/// (the board's silence while off is the link's too) and haptic_jump (the doctor's side).
bool injectBoardFault(const FaultEvent& f, sim::SimJointsController& board,
                      sim::TissueContact& tissue);

/// The scenario's plant-side timeline on the board side (`remedi emulate --scenario`): the
/// input, push, tool (the probe; `declare` is the PC's), fault (the plant's and board's)
/// and world events, each before the board period of its tick, as the in-process run applies
/// them before the write of that tick. The PC side (`remedi run --hal ...
/// --hal-plant-events board`) runs the rest. Allocation-free in beforePeriod().
class BoardTimeline {
 public:
  /// Throws InputError naming the first event the board side cannot run (boardRefusal()).
  BoardTimeline(const Scenario& sc, sim::SimJointsController& board, sim::TissueContact& tissue);
  /// Before board period `tick` (0: the first command of the PC's run): the events due.
  /// Each event runs once, in the first session that reaches its tick.
  void beforePeriod(std::int64_t tick);
  /// Plant-side events applied so far.
  std::size_t applied() const { return applied_; }

 private:
  struct Visitor;
  const Scenario& sc_;
  sim::SimJointsController& board_;
  sim::TissueContact& tissue_;
  WorldSide world_;
  std::size_t next_ = 0;
  std::size_t applied_ = 0;
  std::int64_t push_end_ = -1;
};

/// "" when every plant-side event of the scenario can run on the emulated board; otherwise
/// the error for the first that cannot (a fault of the link, or power_loss).
std::string boardRefusal(const Scenario& sc);

}  // namespace remedi::scenarios
