# Speed lives here, not in unit tests: ./build/bench/remedi_bench (scripts/bench.sh runs it
# pinned to one core and prints the ratios).
add_executable(remedi_bench bench_kinematics.cpp bench_plant.cpp bench_render.cpp bench_tick.cpp
  exam_window.cpp)
target_link_libraries(remedi_bench PRIVATE remedi::scenario_run remedi::sim remedi::controller
  benchmark::benchmark_main remedi_warnings)
target_compile_definitions(remedi_bench PRIVATE REMEDI_BENCH_ROOT="${REMEDI_SOURCE_DIR}")
# The ultrasound image (issue 19).
target_sources(remedi_bench PRIVATE bench_ultrasound.cpp)
target_sources(remedi_bench PRIVATE bench_master_link.cpp)  # issue 17: the master link
# Issue 18: the shadow twin's tick.
target_sources(remedi_bench PRIVATE bench_shadow.cpp)
target_link_libraries(remedi_bench PRIVATE remedi::shadow)
# Issue 16: a whole `remedi run` of a 1 s scenario, less its ticks (start-up and shut-down).
target_sources(remedi_bench PRIVATE bench_startup.cpp)
target_compile_definitions(remedi_bench PRIVATE REMEDI_BENCH_REMEDI="$<TARGET_FILE:remedi>")
add_dependencies(remedi_bench remedi)
