# firmware/: dglogd, the onboard logger (issue 4). Uses common and hal only.
add_library(dgkit_firmware STATIC src/adis16488_driver.cpp src/config.cpp src/devices.cpp
                                  src/pipeline.cpp src/replay.cpp src/replay_faults.cpp src/run.cpp
                                  src/time_sync.cpp src/gpio_driver.cpp
                                  src/ublox_driver.cpp src/status_socket.cpp src/sd_notify.cpp
                                  src/serial_imu_driver.cpp)
add_library(dgkit::firmware ALIAS dgkit_firmware)
target_include_directories(dgkit_firmware PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dgkit_firmware PUBLIC dgkit::common dgkit::hal PRIVATE PkgConfig::TOMLPP)

add_executable(dglogd dglogd/main.cpp)
target_link_libraries(dglogd PRIVATE dgkit::firmware)

# Installation on the payload (docs/dglogd.md, "systemd and udev"), for prefix /usr:
# `cmake --install BUILD --component dglogd --prefix /usr`.
set(DGKIT_SYSTEMD_UNIT_DIR "lib/systemd/system" CACHE STRING "systemd system unit directory (relative to the prefix)")
set(DGKIT_UDEV_RULES_DIR "lib/udev/rules.d" CACHE STRING "udev rules directory (relative to the prefix)")
install(TARGETS dglogd RUNTIME DESTINATION bin COMPONENT dglogd)
install(FILES systemd/dglogd.service DESTINATION ${DGKIT_SYSTEMD_UNIT_DIR} COMPONENT dglogd)
install(FILES systemd/dglogd.sysusers DESTINATION lib/sysusers.d RENAME dglogd.conf COMPONENT dglogd)
install(FILES systemd/dglogd.tmpfiles DESTINATION lib/tmpfiles.d RENAME dglogd.conf COMPONENT dglogd)
install(FILES udev/99-dglogd.rules DESTINATION ${DGKIT_UDEV_RULES_DIR} COMPONENT dglogd)
install(FILES ${PROJECT_SOURCE_DIR}/docs/dglogd.md DESTINATION share/doc/dgkit COMPONENT dglogd)
