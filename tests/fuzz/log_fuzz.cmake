# libFuzzer target for the log reader (docs/log-format.md, section 11). Clang only, opt-in:
#   CXX=clang++ CC=clang cmake -S . -B build/log-fuzz -G Ninja -DDGKIT_FUZZ=ON
# The log sources are compiled into the target itself so they carry the fuzzer's coverage
# instrumentation; the rest of the build is unaffected.
if(DGKIT_FUZZ AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  set(DGKIT_LOG_FUZZ_SOURCES
      ${PROJECT_SOURCE_DIR}/common/src/bytes.cpp ${PROJECT_SOURCE_DIR}/common/src/time.cpp
      ${PROJECT_SOURCE_DIR}/common/src/crc32c.cpp ${PROJECT_SOURCE_DIR}/common/src/log_format.cpp
      ${PROJECT_SOURCE_DIR}/common/src/log_reader.cpp)
  add_executable(log_reader_fuzz fuzz/log_reader_fuzz.cpp ${DGKIT_LOG_FUZZ_SOURCES})
  target_include_directories(log_reader_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/common/include)
  target_link_libraries(log_reader_fuzz PRIVATE nlohmann_json::nlohmann_json)
  target_compile_options(log_reader_fuzz PRIVATE -fsanitize=fuzzer,address,undefined
                                                 -fno-sanitize-recover=all)
  target_link_options(log_reader_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  add_executable(log_fuzz_seeds fuzz/log_fuzz_seeds.cpp)
  target_link_libraries(log_fuzz_seeds PRIVATE dgkit::common)
endif()
