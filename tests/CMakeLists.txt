# One Catch2 executable per source folder (so a unit's tests build without the others');
# every TEST_CASE is registered with CTest by catch_discover_tests.
include(Catch)

add_library(remedi_test_support STATIC
  support/catch_main.cpp
  support/alloc_counter.cpp
)
target_include_directories(remedi_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(remedi_test_support PUBLIC Catch2::Catch2 remedi::sim remedi::controller)
target_compile_definitions(remedi_test_support PUBLIC
  REMEDI_TEST_ROOT="${REMEDI_SOURCE_DIR}"
  REMEDI_BINARY="$<TARGET_FILE:remedi>")

# Every test's scratch files (std::filesystem::temp_directory_path(): runs' outputs, logs,
# videos; and what the processes they start write) go to the build folder's test-tmp/, not
# to /tmp: a whole suite writes about 3 GB there, one folder per test process. The scripts
# that run the suite (scripts/test.sh, scripts/sanitize.sh) empty it first, so the last
# run's files stay for a look and runs do not pile up.
set(REMEDI_TEST_TMP ${CMAKE_BINARY_DIR}/test-tmp)
file(MAKE_DIRECTORY ${REMEDI_TEST_TMP})

function(remedi_test_folder folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(NOT sources)
    return()
  endif()
  set(target remedi_tests_${folder})
  add_executable(${target} ${sources})
  target_link_libraries(${target} PRIVATE remedi_test_support remedi::scenario_run remedi::hal
    urdfdom::urdfdom_model nlohmann_json::nlohmann_json remedi_warnings)
  add_dependencies(${target} remedi)
  # --warn NoTests: a registered name that matches no test case fails instead of passing.
  catch_discover_tests(${target} TEST_PREFIX "${folder}: " EXTRA_ARGS --warn NoTests
    PROPERTIES ENVIRONMENT "TMPDIR=${REMEDI_TEST_TMP}")
  add_test(NAME "${folder}: every test case is registered"
    COMMAND ${CMAKE_COMMAND} -DBINARY=$<TARGET_FILE:${target}>
      -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/${folder}
      -DCTEST=${CMAKE_CTEST_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR}
      "-DPREFIX=${folder}:" -P ${CMAKE_CURRENT_SOURCE_DIR}/check_registered.cmake)
endfunction()

foreach(folder controller hal sim scenarios apps report)
  remedi_test_folder(${folder})
endforeach()
# The report's tests call its down-sampler and decode the browser's PNG screenshots.
find_package(PNG REQUIRED)
target_link_libraries(remedi_tests_report PRIVATE remedi::report PNG::PNG)
# The sweep library's own tests (stats, planning, the sweep file); the CLI's are in apps/.
remedi_test_folder(sweep)
target_link_libraries(remedi_tests_sweep PRIVATE remedi::sweep remedi::scenario_format)
# The shadow twin's library (issue 18); its CLI's tests are in apps/ ("shadow: ...").
remedi_test_folder(shadow)
target_link_libraries(remedi_tests_shadow PRIVATE remedi::shadow)
