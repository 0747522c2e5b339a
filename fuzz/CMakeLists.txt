# libFuzzer target for the wire format: decoding arbitrary bytes, and the re-encode/decode
# round trip of whatever decodes. Built only with clang (scripts/fuzz.sh configures a
# separate clang build); wire.cpp is compiled into the target so that it is instrumented.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_executable(remedi_fuzz_wire fuzz_wire.cpp ${PROJECT_SOURCE_DIR}/hal/src/wire.cpp
    ${PROJECT_SOURCE_DIR}/hal/src/link_key.cpp)
  target_include_directories(remedi_fuzz_wire PRIVATE
    ${PROJECT_SOURCE_DIR}/hal/include ${PROJECT_SOURCE_DIR}/controller/include)
  target_link_libraries(remedi_fuzz_wire PRIVATE Eigen3::Eigen remedi_warnings PkgConfig::SODIUM)
  target_compile_options(remedi_fuzz_wire PRIVATE -fsanitize=fuzzer,address,undefined
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  target_link_options(remedi_fuzz_wire PRIVATE -fsanitize=fuzzer,address,undefined)
endif()

# The sequence filter: a sequence of datagram sequence numbers against serial arithmetic.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_executable(remedi_fuzz_wire_filter fuzz_wire_filter.cpp
    ${PROJECT_SOURCE_DIR}/hal/src/wire_filter.cpp ${PROJECT_SOURCE_DIR}/hal/src/wire.cpp
    ${PROJECT_SOURCE_DIR}/hal/src/link_key.cpp)
  target_include_directories(remedi_fuzz_wire_filter PRIVATE
    ${PROJECT_SOURCE_DIR}/hal/include ${PROJECT_SOURCE_DIR}/controller/include)
  target_link_libraries(remedi_fuzz_wire_filter PRIVATE Eigen3::Eigen remedi_warnings
    PkgConfig::SODIUM)
  target_compile_options(remedi_fuzz_wire_filter PRIVATE -fsanitize=fuzzer,address,undefined
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  target_link_options(remedi_fuzz_wire_filter PRIVATE -fsanitize=fuzzer,address,undefined)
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

# The scenario reader: YAML text -> loadScenario() (validation, defaults, parameter merge).
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_executable(remedi_fuzz_scenario_reader fuzz_scenario_reader.cpp)
  target_link_libraries(remedi_fuzz_scenario_reader PRIVATE remedi::scenario_format remedi_warnings)
  target_compile_definitions(remedi_fuzz_scenario_reader PRIVATE
    REMEDI_SOURCE_DIR="${REMEDI_SOURCE_DIR}")
  target_compile_options(remedi_fuzz_scenario_reader PRIVATE -fsanitize=fuzzer,address,undefined
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  target_link_options(remedi_fuzz_scenario_reader PRIVATE -fsanitize=fuzzer,address,undefined)
endif()

# Both endpoint state machines (board and PC client) fed a sequence of datagrams over
# loopback UDP sockets.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  find_package(Threads REQUIRED)
  add_executable(remedi_fuzz_endpoints fuzz_endpoints.cpp)
  target_link_libraries(remedi_fuzz_endpoints PRIVATE remedi::hal Threads::Threads remedi_warnings)
  target_compile_options(remedi_fuzz_endpoints PRIVATE -fsanitize=fuzzer,address,undefined
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  target_link_options(remedi_fuzz_endpoints PRIVATE -fsanitize=fuzzer,address,undefined)
endif()

# The master link's two receivers (the arm's and the station's) fed datagrams over loopback
# UDP, garbage and datagrams sealed with a fixed key, against invariants (counted once, never
# accepted unless sealed with the key, a copy never accepted twice, the output is the sample).
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_executable(remedi_fuzz_master_link fuzz_master_link.cpp)
  target_link_libraries(remedi_fuzz_master_link PRIVATE remedi::hal remedi_warnings
    PkgConfig::SODIUM)
  target_compile_options(remedi_fuzz_master_link PRIVATE -fsanitize=fuzzer,address,undefined
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  target_link_options(remedi_fuzz_master_link PRIVATE -fsanitize=fuzzer,address,undefined)
endif()

# The mirror's datagram decoder (what `remedi shadow` reads from its port): arbitrary bytes,
# and the round trip of whatever decodes.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_executable(remedi_fuzz_mirror fuzz_mirror.cpp)
  target_link_libraries(remedi_fuzz_mirror PRIVATE remedi::hal remedi_warnings)
  target_compile_options(remedi_fuzz_mirror PRIVATE -fsanitize=fuzzer,address,undefined
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  target_link_options(remedi_fuzz_mirror PRIVATE -fsanitize=fuzzer,address,undefined)
endif()
