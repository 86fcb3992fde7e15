# IMU device codecs (docs/imu-codecs.md).
dgkit_add_test(NAME imu_adis16488_test SOURCES imu/adis16488_test.cpp LIBS dgkit::common
               LABELS unit)
dgkit_add_test(NAME imu_serial_frame_test SOURCES imu/serial_imu_frame_test.cpp LIBS dgkit::common
               LABELS unit)

# libFuzzer target (clang only, -DDGKIT_FUZZ=ON; see docs/imu-codecs.md §3). The codec sources are
# compiled into it with the fuzzer instrumentation.
if(DGKIT_FUZZ AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_executable(imu_serial_fuzz imu/serial_imu_fuzz.cpp
                 ${PROJECT_SOURCE_DIR}/common/src/serial_imu_frame.cpp
                 ${PROJECT_SOURCE_DIR}/common/src/adis16488.cpp
                 ${PROJECT_SOURCE_DIR}/common/src/bytes.cpp)
  target_include_directories(imu_serial_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/common/include)
  target_link_libraries(imu_serial_fuzz PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json
                                                dgkit_test_paths)
  target_compile_options(imu_serial_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(imu_serial_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
endif()
