# libFuzzer target for the wire format: decoding arbitrary bytes, and the re-encode/decode
# round trip of whatever decodes. Built only with clang (scripts/fuzz.sh configures a
# separate clang build); wire.cpp is compiled into the target so that it is instrumented.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_executable(remedi_fuzz_wire fuzz_wire.cpp ${PROJECT_SOURCE_DIR}/hal/src/wire.cpp)
  target_include_directories(remedi_fuzz_wire PRIVATE
    ${PROJECT_SOURCE_DIR}/hal/include ${PROJECT_SOURCE_DIR}/controller/include)
  target_link_libraries(remedi_fuzz_wire PRIVATE Eigen3::Eigen remedi_warnings)
  target_compile_options(remedi_fuzz_wire PRIVATE -fsanitize=fuzzer,address,undefined
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  target_link_options(remedi_fuzz_wire PRIVATE -fsanitize=fuzzer,address,undefined)
endif()

# The sequence filter: a sequence of datagram sequence numbers against serial arithmetic.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_executable(remedi_fuzz_wire_filter fuzz_wire_filter.cpp
    ${PROJECT_SOURCE_DIR}/hal/src/wire_filter.cpp ${PROJECT_SOURCE_DIR}/hal/src/wire.cpp)
  target_include_directories(remedi_fuzz_wire_filter PRIVATE
    ${PROJECT_SOURCE_DIR}/hal/include ${PROJECT_SOURCE_DIR}/controller/include)
  target_link_libraries(remedi_fuzz_wire_filter PRIVATE Eigen3::Eigen remedi_warnings)
  target_compile_options(remedi_fuzz_wire_filter PRIVATE -fsanitize=fuzzer,address,undefined
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  target_link_options(remedi_fuzz_wire_filter PRIVATE -fsanitize=fuzzer,address,undefined)
endif()
