# firmware/: dglogd, the onboard logger (issue 4). Uses common and hal only.
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
add_library(dgkit_firmware STATIC src/adis16488_driver.cpp src/config.cpp src/devices.cpp
                                  src/pipeline.cpp src/replay.cpp src/run.cpp
                                  src/time_sync.cpp src/gpio_driver.cpp
                                  src/ublox_driver.cpp src/status_socket.cpp src/sd_notify.cpp)
add_library(dgkit::firmware ALIAS dgkit_firmware)
target_include_directories(dgkit_firmware PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dgkit_firmware PUBLIC dgkit::common dgkit::hal PRIVATE PkgConfig::TOMLPP)

add_executable(dglogd dglogd/main.cpp)
target_link_libraries(dglogd PRIVATE dgkit::firmware)
