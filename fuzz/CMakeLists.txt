# Every target below is one libFuzzer executable with ASan and UBSan; remedi_fuzz_target()
# adds the flags they all share, so that a target names only its sources and libraries.
function(remedi_fuzz_target name)
  cmake_parse_arguments(FUZZ "" "" "SOURCES;LIBS;INCLUDES;DEFINITIONS" ${ARGN})
  add_executable(${name} ${FUZZ_SOURCES})
  if(FUZZ_INCLUDES)
    target_include_directories(${name} PRIVATE ${FUZZ_INCLUDES})
  endif()
  target_link_libraries(${name} PRIVATE ${FUZZ_LIBS} remedi_warnings)
  if(FUZZ_DEFINITIONS)
    target_compile_definitions(${name} PRIVATE ${FUZZ_DEFINITIONS})
  endif()
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endfunction()

# The wire format: decoding arbitrary bytes, and the re-encode/decode round trip of whatever
# decodes. Built only with clang (scripts/fuzz.sh configures a separate clang build); the
# sources it tests are compiled into the target so that they are instrumented.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  remedi_fuzz_target(remedi_fuzz_wire
    SOURCES fuzz_wire.cpp ${PROJECT_SOURCE_DIR}/hal/src/wire.cpp
      ${PROJECT_SOURCE_DIR}/hal/src/link_key.cpp
    INCLUDES ${PROJECT_SOURCE_DIR}/hal/include ${PROJECT_SOURCE_DIR}/controller/include
    LIBS Eigen3::Eigen PkgConfig::SODIUM)

  # The sequence filter: a sequence of datagram sequence numbers against serial arithmetic.
  remedi_fuzz_target(remedi_fuzz_wire_filter
    SOURCES fuzz_wire_filter.cpp ${PROJECT_SOURCE_DIR}/hal/src/wire_filter.cpp
      ${PROJECT_SOURCE_DIR}/hal/src/wire.cpp ${PROJECT_SOURCE_DIR}/hal/src/link_key.cpp
    INCLUDES ${PROJECT_SOURCE_DIR}/hal/include ${PROJECT_SOURCE_DIR}/controller/include
    LIBS Eigen3::Eigen PkgConfig::SODIUM)
endif()

# In the fuzz build only (scripts/fuzz.sh sets it): the libraries the targets below link are
# compiled with coverage instrumentation and the sanitizers too, so that libFuzzer sees their
# branches and ASan/UBSan check them. Whatever else links them then links the sanitizers.
option(REMEDI_FUZZ_INSTRUMENT_LIBS "Instrument the project libraries for libFuzzer" OFF)
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang" AND REMEDI_FUZZ_INSTRUMENT_LIBS)
  foreach(lib remedi_controller remedi_hal remedi_scenario_format remedi_scenario_eval
      remedi_scenario_run)
    target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link,address,undefined
      -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
    target_link_options(${lib} INTERFACE -fsanitize=address,undefined)
  endforeach()
endif()

if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  # The scenario reader: YAML text -> loadScenario() (validation, defaults, parameter merge).
  remedi_fuzz_target(remedi_fuzz_scenario_reader
    SOURCES fuzz_scenario_reader.cpp
    LIBS remedi::scenario_format
    DEFINITIONS REMEDI_SOURCE_DIR="${REMEDI_SOURCE_DIR}")

  # Both endpoint state machines (board and PC client) fed a sequence of datagrams over
  # loopback UDP sockets.
  find_package(Threads REQUIRED)
  remedi_fuzz_target(remedi_fuzz_endpoints
    SOURCES fuzz_endpoints.cpp
    LIBS remedi::hal Threads::Threads)

  # The master link's two receivers (the arm's and the station's) fed datagrams over
  # loopback UDP, garbage and datagrams sealed with a fixed key, against invariants (counted
  # once, never accepted unless sealed with the key, a copy never accepted twice, the output
  # is the sample).
  remedi_fuzz_target(remedi_fuzz_master_link
    SOURCES fuzz_master_link.cpp
    LIBS remedi::hal PkgConfig::SODIUM)

  # The mirror's datagram decoder (what `remedi shadow` reads from its port): arbitrary
  # bytes, and the round trip of whatever decodes.
  remedi_fuzz_target(remedi_fuzz_mirror
    SOURCES fuzz_mirror.cpp
    LIBS remedi::hal)
endif()
