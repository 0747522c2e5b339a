# The plant side: MuJoCo, drives and sensors, the offscreen renderer and the video writer.
# OSMesa is not linked: sim/src/renderer.cpp opens it (dlopen) when the first Renderer is made,
# so that a run without pictures does not load it and the libLLVM it brings (some 80 ms at
# every start). Its headers come from pkg-config; its file is looked up here once.
find_package(PNG REQUIRED)
add_subdirectory(params)
file(GLOB REMEDI_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(remedi_sim ${REMEDI_SIM_SOURCES})
add_library(remedi::sim ALIAS remedi_sim)
target_include_directories(remedi_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_library(REMEDI_OSMESA_LIBRARY NAMES OSMesa HINTS ${OSMESA_LIBRARY_DIRS} REQUIRED)
file(REAL_PATH "${REMEDI_OSMESA_LIBRARY}" remedi_osmesa_file)
set_property(SOURCE src/renderer.cpp APPEND PROPERTY COMPILE_DEFINITIONS
  REMEDI_OSMESA_LIBRARY="${remedi_osmesa_file}")
target_include_directories(remedi_sim PRIVATE ${OSMESA_INCLUDE_DIRS})
# FXAA's per-pixel passes are loops GCC vectorises at -O3 only (its -O2 cost model is "very
# cheap"): 2-3 times faster.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" OR CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  set_property(SOURCE src/fxaa.cpp APPEND PROPERTY COMPILE_OPTIONS -O3)
endif()
target_link_libraries(remedi_sim
  PUBLIC remedi::controller remedi::hal remedi::sim_params mujoco::mujoco
  PRIVATE PNG::PNG ${CMAKE_DL_LIBS} remedi_warnings)
