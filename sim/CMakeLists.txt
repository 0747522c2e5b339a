# The plant side: MuJoCo, OSMesa, and (with the joint-level issue) drives and sensors.
find_package(PNG REQUIRED)
add_subdirectory(params)
file(GLOB REMEDI_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(remedi_sim ${REMEDI_SIM_SOURCES})
add_library(remedi::sim ALIAS remedi_sim)
target_include_directories(remedi_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(remedi_sim
  PUBLIC remedi::controller remedi::hal remedi::sim_params mujoco::mujoco
  PRIVATE PkgConfig::OSMESA PNG::PNG remedi_warnings)
