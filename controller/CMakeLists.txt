# What the arm's real-time PC runs. Eigen and urdfdom only: no MuJoCo include path.
# Sources are globbed so that parallel work on different units never edits this file.
file(GLOB REMEDI_CONTROLLER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(remedi_controller ${REMEDI_CONTROLLER_SOURCES})
add_library(remedi::controller ALIAS remedi_controller)
target_include_directories(remedi_controller PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(remedi_controller
  PUBLIC Eigen3::Eigen
  PRIVATE urdfdom::urdfdom_model remedi_warnings)
target_compile_definitions(remedi_controller PUBLIC EIGEN_MPL2_ONLY)
remedi_mujoco_free(remedi_controller)
