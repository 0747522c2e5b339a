file(GLOB REMEDI_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/remedi/*.cpp)
add_executable(remedi ${REMEDI_APP_SOURCES})
target_link_libraries(remedi PRIVATE remedi::scenario_run remedi::sim remedi::controller remedi::report
  CLI11::CLI11 nlohmann_json::nlohmann_json remedi_warnings)
target_link_libraries(remedi PRIVATE remedi::sweep)
target_link_libraries(remedi PRIVATE remedi::shadow)
target_compile_definitions(remedi PRIVATE
  REMEDI_VERSION="${PROJECT_VERSION}"
  REMEDI_DEFAULT_ROOT="${REMEDI_SOURCE_DIR}")
set_target_properties(remedi PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_link_libraries(remedi PRIVATE PkgConfig::SODIUM)  # remedi keygen: randombytes_buf
