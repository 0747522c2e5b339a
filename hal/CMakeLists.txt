# The JointsController seam and its plain types. Controller types only: no MuJoCo.
# libsodium (Debian libsodium-dev): the board link's optional MAC and its random session ids.
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET GLOBAL libsodium)
file(GLOB REMEDI_HAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(remedi_hal ${REMEDI_HAL_SOURCES})
add_library(remedi::hal ALIAS remedi_hal)
target_include_directories(remedi_hal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(remedi_hal PUBLIC remedi::controller PRIVATE remedi_warnings
  PkgConfig::SODIUM)
remedi_mujoco_free(remedi_hal)
