# The scenario runner library: parse, validate, schedule, expectations, logs.
file(GLOB REMEDI_SCENARIOS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(remedi_scenarios ${REMEDI_SCENARIOS_SOURCES})
add_library(remedi::scenarios ALIAS remedi_scenarios)
target_include_directories(remedi_scenarios PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(remedi_scenarios
  PUBLIC remedi::sim remedi::controller yaml-cpp
  PRIVATE nlohmann_json::nlohmann_json remedi_warnings)
