# Sweeps (docs/sweeps.md): the sweep file and its plan of runs (sweep.cpp), the executors
# that run them as `remedi run` child processes, here or as a Slurm array task
# (executor.cpp), and the aggregation into sweep.csv and sweep.json (collect.cpp,
# stats.cpp). Uses the scenario format only (to check the base scenarios and the summary
# paths); no MuJoCo, no simulated world: the runs are other processes.
add_library(remedi_sweep
  src/collect.cpp
  src/executor.cpp
  src/files.cpp
  src/stats.cpp
  src/sweep.cpp
)
add_library(remedi::sweep ALIAS remedi_sweep)
target_include_directories(remedi_sweep PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(remedi_sweep
  PUBLIC nlohmann_json::nlohmann_json
  PRIVATE remedi::scenario_format yaml-cpp remedi_warnings)
remedi_mujoco_free(remedi_sweep)
