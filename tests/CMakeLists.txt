include(GoogleTest)

# dgkit_add_test(NAME name SOURCES a.cpp ... LIBS lib ... LABELS unit|integration|realdata|slow ...)
# Builds one GoogleTest executable and registers each TEST with CTest under the labels.
# Tests find the real data through DGKIT_DATA_DIR and the source tree through DGKIT_SOURCE_DIR.
function(dgkit_add_test)
  cmake_parse_arguments(T "" "NAME;TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_definitions(${T_NAME} PRIVATE DGKIT_DATA_DIR="${DGKIT_DATA_DIR}"
                                               DGKIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                               DGKIT_BINARY_DIR="${PROJECT_BINARY_DIR}")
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
foreach(fragment IN LISTS DGKIT_TEST_FRAGMENTS)
  if(fragment MATCHES "/bench/" AND NOT DGKIT_BUILD_BENCHMARKS)
    continue()
  endif()
  include(${fragment})
endforeach()
