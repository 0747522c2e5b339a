# Speed lives here, not in unit tests: ./build/bench/remedi_bench
add_executable(remedi_bench bench_kinematics.cpp bench_plant.cpp bench_render.cpp)
target_link_libraries(remedi_bench PRIVATE remedi::sim remedi::controller benchmark::benchmark_main
  remedi_warnings)
target_compile_definitions(remedi_bench PRIVATE REMEDI_BENCH_ROOT="${REMEDI_SOURCE_DIR}")
