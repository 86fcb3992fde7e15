# libFuzzer targets for the firmware's configuration and serial IMU layout and the ground's file
# readers (docs/robustness.md, "Fuzzing"). Clang only, opt-in; the `fuzz` preset builds the whole
# tree with -fsanitize=fuzzer-no-link,address,undefined so the libraries these targets link carry
# the fuzzer's coverage instrumentation. tools/fuzz.sh builds and runs them.
if(DGKIT_FUZZ AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  function(dgkit_add_fuzzer name)
    add_executable(${name} fuzz/${name}.cpp)
    target_link_libraries(${name} PRIVATE ${ARGN})
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/fuzz)
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined
                                           -fno-sanitize-recover=all)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  endfunction()
  dgkit_add_fuzzer(config_fuzz dgkit::firmware dgkit::common)
  if(TARGET dgkit_photo AND TARGET dgkit_dg)
    dgkit_add_fuzzer(photo_fuzz dgkit::photo dgkit::dg)
  endif()
  if(TARGET dgkit_pos AND TARGET dgkit_ins AND TARGET dgkit_gnss AND TARGET dgkit_report)
    dgkit_add_fuzzer(pos_fuzz dgkit::pos dgkit::ins dgkit::gnss dgkit::report)
  endif()
  if(TARGET dgkit_calib AND TARGET dgkit_report)
    dgkit_add_fuzzer(calib_fuzz dgkit::calib dgkit::report)
  endif()
endif()
