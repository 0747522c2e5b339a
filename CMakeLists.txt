cmake_minimum_required(VERSION 3.22)
project(remedi VERSION 0.1.0 LANGUAGES C CXX)

# One library target per folder (DESIGN.md): controller and hal never see MuJoCo.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(REMEDI_WERROR "Treat warnings as errors" OFF)
add_library(remedi_warnings INTERFACE)
target_compile_options(remedi_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wconversion -Wno-sign-conversion -Wnon-virtual-dtor -Wold-style-cast)
# GCC 12 reports -Wrestrict on plain std::string concatenation at -O2 (GCC bug 105651,
# fixed in 13): a false positive that would otherwise hide real warnings.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(remedi_warnings INTERFACE -Wno-restrict)
endif()
if(REMEDI_WERROR)
  target_compile_options(remedi_warnings INTERFACE -Werror)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
find_package(mujoco 2.2.2 EXACT REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Catch2 2 REQUIRED)
find_package(benchmark QUIET)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)

# remedi_mujoco_free(TARGET): the target's own sources cannot include MuJoCo. Its headers
# live under /usr/include, visible to everyone, so a folder of same-named headers that stop
# the build with #error goes first on the target's include path (cmake/mujoco_free/).
function(remedi_mujoco_free target)
  target_include_directories(${target} BEFORE PRIVATE ${PROJECT_SOURCE_DIR}/cmake/mujoco_free)
endfunction()

# Where the binaries look for models/ and scenarios/ unless told otherwise.
set(REMEDI_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")

add_subdirectory(controller)
add_subdirectory(hal)
add_subdirectory(sim)
add_subdirectory(scenarios)
add_subdirectory(report)
add_subdirectory(sweep)
add_subdirectory(shadow)
add_subdirectory(apps)
add_subdirectory(fuzz)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(benchmark_FOUND)
  add_subdirectory(bench)
endif()
