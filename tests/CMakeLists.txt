include(GoogleTest)

# The dgsim the replay tests run (tests/cli_runner.hpp Dgsim()): this build's, or in a payload-only
# build the host one named by DGKIT_DGSIM_EXECUTABLE (empty: those tests skip, saying why).
if(DGKIT_DGSIM_EXECUTABLE)
  set(DGKIT_TEST_DGSIM "${DGKIT_DGSIM_EXECUTABLE}")
elseif(NOT DGKIT_PAYLOAD_ONLY)
  set(DGKIT_TEST_DGSIM "${PROJECT_BINARY_DIR}/tools/dgsim")
else()
  set(DGKIT_TEST_DGSIM "")
endif()
# In a cross build, the programs this tree builds run through the emulator (qemu-aarch64 -L ...),
# passed to the tests as one space-separated string (tests/cli_runner.hpp TargetCommand()).
if(CMAKE_CROSSCOMPILING AND CMAKE_CROSSCOMPILING_EMULATOR)
  list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " DGKIT_TEST_EMULATOR)
else()
  set(DGKIT_TEST_EMULATOR "")
endif()

# The paths the tests use (tests/test_paths.hpp): one generated source per build, so that no test
# object carries an absolute path in its flags (a fresh clone reuses the compiler cache).
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/test_paths.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/test_paths.cpp
               @ONLY)
add_library(dgkit_test_paths STATIC ${CMAKE_CURRENT_BINARY_DIR}/test_paths.cpp)
target_include_directories(dgkit_test_paths PUBLIC ${PROJECT_SOURCE_DIR}/tests)

# dgkit_add_test(NAME name SOURCES a.cpp ... LIBS lib ... LABELS unit|integration|realdata|slow ...)
# Builds one GoogleTest executable and registers each TEST with CTest under the labels.
# Tests find the real data through DGKIT_DATA_DIR and the source tree through DGKIT_SOURCE_DIR.
function(dgkit_add_test)
  cmake_parse_arguments(T "" "NAME;TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} dgkit_test_paths GTest::gtest GTest::gmock
                                          GTest::gtest_main)
  target_include_directories(${T_NAME} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  gtest_discover_tests(${T_NAME} TEST_LIST ${T_NAME}_TESTS PROPERTIES TIMEOUT ${T_TIMEOUT}
                       DISCOVERY_TIMEOUT 60)
  # The labels are set by a script that CTest runs after the discovered tests are defined:
  # gtest_discover_tests would split a list of several labels into separate arguments and keep
  # only the first.
  set(labels_script ${CMAKE_CURRENT_BINARY_DIR}/${T_NAME}_labels.cmake)
  file(WRITE ${labels_script}
       "foreach(test IN LISTS ${T_NAME}_TESTS)\n"
       "  set_tests_properties(\"\${test}\" PROPERTIES LABELS \"${T_LABELS}\")\n"
       "endforeach()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${labels_script})
endfunction()

dgkit_add_test(NAME common_time_test SOURCES common/time_test.cpp LIBS dgkit::common LABELS unit)
dgkit_add_test(NAME common_gps_seconds_test SOURCES common/gps_seconds_test.cpp LIBS dgkit::common
               LABELS unit)
dgkit_add_test(NAME common_progress_test SOURCES common/progress_test.cpp LIBS dgkit::common LABELS unit)
dgkit_add_test(NAME common_bytes_test SOURCES common/bytes_test.cpp LIBS dgkit::common LABELS unit)
dgkit_add_test(NAME common_rotation_test SOURCES common/rotation_test.cpp LIBS dgkit::common LABELS unit)
dgkit_add_test(NAME common_pps_pairing_test SOURCES common/pps_pairing_test.cpp LIBS dgkit::common LABELS unit)

# Areas register their own tests in fragments tests/<area>/*.cmake.
file(GLOB DGKIT_TEST_FRAGMENTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cmake)
list(SORT DGKIT_TEST_FRAGMENTS)
# DGKIT_PAYLOAD_ONLY: only the areas of common, hal and firmware.
set(DGKIT_PAYLOAD_TEST_AREAS firmware fwdrivers hal imu log package ublox ubx)
foreach(fragment IN LISTS DGKIT_TEST_FRAGMENTS)
  if(fragment MATCHES "/bench/" AND NOT DGKIT_BUILD_BENCHMARKS)
    continue()
  endif()
  get_filename_component(area ${fragment} DIRECTORY)
  get_filename_component(area ${area} NAME)
  if(DGKIT_PAYLOAD_ONLY AND NOT area IN_LIST DGKIT_PAYLOAD_TEST_AREAS)
    continue()
  endif()
  include(${fragment})
endforeach()
