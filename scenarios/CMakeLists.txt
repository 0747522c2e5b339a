# The scenarios, in three libraries, each above the one before (explicit source lists: a
# new source file says here which job it does):
# - remedi_scenario_format: the scenario as plain data and its YAML (the reader, the timeline
#   and its event registry, the parameter sections, the expectations' syntax, the resolved
#   scenario.yaml), the log's columns and summary.json's contents. No MuJoCo and no
#   remedi::sim: a file can be read, checked and written back without the simulated world.
# - remedi_scenario_eval: pure functions of the log's rows: the expectations accumulated
#   tick by tick and judged, the log row and its CSV writer, the output files. No MuJoCo.
# - remedi_scenario_run: the runner (the 1 kHz loop over hal::JointsController), the PC
#   side's drivers (arm manager, joint level), the doctor's side, the video.
set(REMEDI_SCENARIOS_INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include)

add_library(remedi_scenario_format
  src/arm_params_yaml.cpp
  src/controller_params_yaml.cpp
  src/expectation_spec.cpp
  src/log_columns.cpp
  src/param_fields.cpp
  src/params_yaml.cpp
  src/runner_summary.cpp
  src/scenario.cpp
  src/scenario_docs.cpp
  src/scenario_emit.cpp
  src/scenario_events.cpp
  src/scenario_expect.cpp
  src/scenario_fields.cpp
  src/scenario_master.cpp
  src/scenario_params.cpp
  src/scenario_reader.cpp
  src/scenario_timeline.cpp
  src/yaml_util.cpp
)
add_library(remedi::scenario_format ALIAS remedi_scenario_format)
target_include_directories(remedi_scenario_format PUBLIC ${REMEDI_SCENARIOS_INCLUDE})
target_link_libraries(remedi_scenario_format
  PUBLIC remedi::controller remedi::hal remedi::sim_params yaml-cpp
  PRIVATE nlohmann_json::nlohmann_json remedi_warnings)
remedi_mujoco_free(remedi_scenario_format)

add_library(remedi_scenario_eval
  src/expectation.cpp
  src/log.cpp
  src/log_number.cpp
  src/output_files.cpp
)
add_library(remedi::scenario_eval ALIAS remedi_scenario_eval)
target_include_directories(remedi_scenario_eval PUBLIC ${REMEDI_SCENARIOS_INCLUDE})
target_link_libraries(remedi_scenario_eval
  PUBLIC remedi::scenario_format
  PRIVATE remedi_warnings)
remedi_mujoco_free(remedi_scenario_eval)

add_library(remedi_scenario_run
  src/runner.cpp
  src/runner_arm.cpp
  src/runner_joint_level.cpp
  src/runner_world.cpp
  src/teleop.cpp
  src/video_recorder.cpp
)
add_library(remedi::scenario_run ALIAS remedi_scenario_run)
target_include_directories(remedi_scenario_run PUBLIC ${REMEDI_SCENARIOS_INCLUDE})
target_link_libraries(remedi_scenario_run
  PUBLIC remedi::scenario_eval remedi::scenario_format remedi::sim remedi::controller
  PRIVATE remedi_warnings)

# The docs' key tables from the registry (docs/scenarios.md; `--check` fails when they
# differ, `--write` rewrites them). Links the format alone, which proves that it stands
# alone.
add_executable(remedi_scenario_keys tools/scenario_keys.cpp)
target_link_libraries(remedi_scenario_keys PRIVATE remedi::scenario_format remedi_warnings)
remedi_mujoco_free(remedi_scenario_keys)
# The ultrasound image: the anatomy in models/patient.yaml (issue 19).
target_sources(remedi_scenario_format PRIVATE src/anatomy_yaml.cpp)
