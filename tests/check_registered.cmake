# A CTest test per test binary, run with cmake -P: the suite must not lose tests silently.
# A binary that crashes at start (as under a sanitizer that clashes with it) makes CTest's
# discovery register nothing, and a test name that CMake splits (a ';' is a list separator)
# registers entries that match no test case and "pass" having run nothing. So this checks
#  1. the binary lists as many test cases as its sources declare (TEST_CASE & co.);
#  2. the names CTest registered are exactly the names the binary lists.
# Inputs: -DBINARY=... -DSOURCE_DIR=... -DCTEST=... -DBUILD_DIR=... -DPREFIX=folder:
file(GLOB sources "${SOURCE_DIR}/*.cpp")
set(declared 0)
foreach(source IN LISTS sources)
  file(STRINGS "${source}" lines
    REGEX "^[ \t]*(TEST_CASE|TEST_CASE_METHOD|TEMPLATE_TEST_CASE|SCENARIO)[ \t]*\\(")
  list(LENGTH lines n)
  math(EXPR declared "${declared} + ${n}")
endforeach()

execute_process(COMMAND "${BINARY}" --list-test-names-only
  OUTPUT_VARIABLE listed_text RESULT_VARIABLE listed_result)
# Catch2 v2 exits with the number of tests listed; a crash shows as a signal name.
if(NOT listed_result MATCHES "^[0-9]+$")
  message(FATAL_ERROR "${BINARY}: listing its tests failed: ${listed_result}")
endif()
if(listed_text MATCHES ";")
  message(FATAL_ERROR "${BINARY}: a test name contains ';', which CMake splits into several "
    "CTest entries that run nothing; use another character")
endif()
string(REPLACE "\n" ";" listed "${listed_text}")
list(FILTER listed EXCLUDE REGEX "^[ \t]*$")
list(LENGTH listed n_listed)
if(NOT n_listed EQUAL declared)
  message(FATAL_ERROR "${BINARY}: lists ${n_listed} test cases, its sources in ${SOURCE_DIR} "
    "declare ${declared}")
endif()

# What CTest itself registered (its JSON listing), not a guess at its files.
execute_process(COMMAND "${CTEST}" --show-only=json-v1 WORKING_DIRECTORY "${BUILD_DIR}"
  OUTPUT_VARIABLE json RESULT_VARIABLE ctest_result)
if(NOT ctest_result EQUAL 0)
  message(FATAL_ERROR "ctest --show-only failed in ${BUILD_DIR}: ${ctest_result}")
endif()
string(JSON n_tests LENGTH "${json}" tests)
set(registered "")
math(EXPR last "${n_tests} - 1")
foreach(i RANGE ${last})
  string(JSON name GET "${json}" tests ${i} name)
  string(FIND "${name}" "${PREFIX}" at)
  if(at EQUAL 0 AND NOT name MATCHES "every test case is registered$")
    string(LENGTH "${PREFIX}" len)
    string(SUBSTRING "${name}" ${len} -1 name)
    string(STRIP "${name}" name)
    list(APPEND registered "${name}")
  endif()
endforeach()
list(LENGTH registered n_registered)
if(NOT n_registered EQUAL n_listed)
  message(FATAL_ERROR "CTest registered ${n_registered} tests from ${BINARY}, which lists "
    "${n_listed}: discovery failed or a name was split")
endif()
foreach(name IN LISTS listed)
  string(STRIP "${name}" name)
  list(FIND registered "${name}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "test case '${name}' of ${BINARY} is not registered with CTest")
  endif()
endforeach()
message(STATUS "${BINARY}: ${n_listed} test cases, all registered")
