# dgkit_common: time, errors, bytes, progress, the log format, device codecs. Uses Eigen only.
# Each area lists its sources in its own fragment so that areas can grow independently.
set(DGKIT_COMMON_SOURCES src/bytes.cpp src/progress.cpp src/rotation.cpp src/time.cpp
    src/pps_pairing.cpp src/csv.cpp src/gps_seconds.cpp)
include(${CMAKE_CURRENT_SOURCE_DIR}/log.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/ubx.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/imu.cmake OPTIONAL)

add_library(dgkit_common STATIC ${DGKIT_COMMON_SOURCES})
add_library(dgkit::common ALIAS dgkit_common)
target_include_directories(dgkit_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dgkit_common PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
target_compile_definitions(dgkit_common PUBLIC DGKIT_VERSION="${PROJECT_VERSION}")
