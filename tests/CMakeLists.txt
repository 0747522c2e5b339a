# One Catch2 executable; every TEST_CASE is registered with CTest by catch_discover_tests.
include(Catch)

add_library(remedi_test_support STATIC
  support/catch_main.cpp
  support/alloc_counter.cpp
)
target_include_directories(remedi_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(remedi_test_support PUBLIC Catch2::Catch2 remedi::sim remedi::controller)

add_executable(remedi_tests
  controller/test_robot_model.cpp
  controller/test_kinematics.cpp
  sim/test_plant.cpp
  sim/test_renderer.cpp
  scenarios/test_arm_params.cpp
  apps/test_cli_kinematics.cpp
)
target_link_libraries(remedi_tests PRIVATE remedi_test_support remedi::scenarios
  urdfdom::urdfdom_model nlohmann_json::nlohmann_json remedi_warnings)
target_compile_definitions(remedi_tests PRIVATE
  REMEDI_TEST_ROOT="${REMEDI_SOURCE_DIR}"
  REMEDI_BINARY="$<TARGET_FILE:remedi>")
add_dependencies(remedi_tests remedi)
catch_discover_tests(remedi_tests)
