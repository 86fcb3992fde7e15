# libFuzzer target for the UBX framer and decoders (docs/ubx.md). Clang only, opt-in:
#   CXX=clang++ CC=clang cmake -S . -B build/ubx-fuzz -G Ninja -DDGKIT_FUZZ=ON
#   cmake --build build/ubx-fuzz --target ubx_fuzz && build/ubx-fuzz/tests/ubx_fuzz -max_total_time=60
# The UBX sources are compiled into the target so they carry the fuzzer's instrumentation.
if(DGKIT_FUZZ AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_executable(ubx_fuzz fuzz/ubx_fuzz.cpp ${PROJECT_SOURCE_DIR}/common/src/bytes.cpp
                          ${PROJECT_SOURCE_DIR}/common/src/ubx.cpp
                          ${PROJECT_SOURCE_DIR}/common/src/ubx_messages.cpp)
  target_include_directories(ubx_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/common/include)
  target_link_libraries(ubx_fuzz PRIVATE nlohmann_json::nlohmann_json)
  target_compile_options(ubx_fuzz PRIVATE -fsanitize=fuzzer,address,undefined
                                          -fno-sanitize-recover=all)
  target_link_options(ubx_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
endif()
