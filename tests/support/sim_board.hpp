// The simulated board as the emulator tests use it: the project's models/ loaded through
// the scenario format's loaders, the patient's tissue, and a SimJointsController reset to
// the initial angles with the encoders homed. `seed` seeds the board's sensor noise.
#pragma once

#include <cstdint>

#include "remedi/scenarios/arm_params_yaml.hpp"
#include "remedi/scenarios/params_yaml.hpp"
#include "remedi/scenarios/yaml_util.hpp"
#include "remedi/sim/sim_joints_controller.hpp"
#include "remedi/sim/tissue.hpp"
#include "support/mujoco_fixture.hpp"

namespace remedi::test {

struct SimBoard {
  explicit SimBoard(std::uint64_t seed) : board{plant, model, firmware, plant_params, seed} {
    board.reset(q_init, true);
  }
  RobotModel model = RobotModel::fromUrdfFile(projectPath("models/remedi_arm.urdf"));
  sim::Plant plant{projectPath("models/remedi_scene.xml")};
  sim::PlantParams plant_params = scenarios::loadPlantParams(
      scenarios::loadYamlFile(projectPath("models/plant.yaml")), "plant.yaml");
  FirmwareParams firmware =
      scenarios::loadFirmwareParams(scenarios::loadYamlFile(projectPath("models/firmware.yaml")),
                                    "firmware.yaml", model, plant_params);
  sim::PatientParams patient = scenarios::loadPatientParams(
      scenarios::loadYamlFile(projectPath("models/patient.yaml")), "patient.yaml");
  sim::TissueContact tissue{plant, patient};
  sim::SimJointsController board;
  Vector7d q_init = scenarios::loadArmParams(projectPath("models/arm_params.yaml")).q_init;
};

}  // namespace remedi::test
