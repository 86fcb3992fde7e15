dgkit_add_test(NAME firmware_config_test SOURCES firmware/config_test.cpp LIBS dgkit::firmware LABELS unit)
dgkit_add_test(NAME dglogd_cli_test SOURCES firmware/dglogd_cli_test.cpp LABELS integration)
add_dependencies(dglogd_cli_test dglogd)
dgkit_add_test(NAME firmware_time_sync_test SOURCES firmware/time_sync_test.cpp LIBS dgkit::firmware LABELS unit)
dgkit_add_test(NAME firmware_spsc_ring_test SOURCES firmware/spsc_ring_test.cpp LIBS dgkit::firmware Threads::Threads LABELS unit)
dgkit_add_test(NAME firmware_pipeline_test SOURCES firmware/pipeline_test.cpp LIBS dgkit::firmware Threads::Threads LABELS unit)
dgkit_add_test(NAME firmware_adis16488_driver_test SOURCES firmware/adis16488_driver_test.cpp LIBS dgkit::firmware Threads::Threads LABELS unit)
dgkit_add_test(NAME firmware_serial_imu_driver_test SOURCES firmware/serial_imu_driver_test.cpp LIBS dgkit::firmware Threads::Threads LABELS unit)
# dglogd --replay on dgsim's smoke preset (runs the dgsim and dglogd binaries).
dgkit_add_test(NAME firmware_replay_test SOURCES firmware/replay_test.cpp LIBS dgkit::firmware
               LABELS integration)
add_dependencies(firmware_replay_test dglogd)
# The same on the 10-minute ADIS-300 flight at 2460 Hz (tools/dgsim/scenarios/adis-300-hil.toml).
dgkit_add_test(NAME firmware_replay_hil_test SOURCES firmware/replay_test.cpp LIBS dgkit::firmware
               LABELS slow TIMEOUT 900)
target_compile_definitions(firmware_replay_hil_test PRIVATE DGKIT_REPLAY_HIL=1)
add_dependencies(firmware_replay_hil_test dglogd)
# Issue 4 must-show 3: kill -9 at 100 moments, SIGTERM, full disk (runs dgsim and dglogd).
dgkit_add_test(NAME firmware_faults_test SOURCES firmware/faults_test.cpp LIBS dgkit::common
               LABELS slow TIMEOUT 600)
add_dependencies(firmware_faults_test dglogd)
# dglogd --config on a pty with sd_notify, the watchdog and the status socket (runs dglogd).
dgkit_add_test(NAME dglogd_run_test SOURCES firmware/dglogd_run_test.cpp LIBS dgkit::hal
               LABELS integration)
add_dependencies(dglogd_run_test dglogd)
# The serial (MMQ-G) IMU driver in replay of dgsim's UAV-MMQG-300 flight.
dgkit_add_test(NAME firmware_serial_imu_replay_test SOURCES firmware/serial_imu_replay_test.cpp
               LIBS dgkit::hal LABELS integration)
add_dependencies(firmware_serial_imu_replay_test dglogd)
# dglogd --replay --faults: every fault of a schedule in the log, nothing lost outside the
# windows, bad schedules refused, SIGHUP noted (issue 14, the soak's fault injection).
dgkit_add_test(NAME firmware_replay_faults_test SOURCES firmware/replay_faults_test.cpp
               LIBS dgkit::firmware LABELS integration)
add_dependencies(firmware_replay_faults_test dglogd)
# The tests that run dgsim: this build's (a payload-only build runs a host dgsim, DGKIT_DGSIM_EXECUTABLE).
if(TARGET dgsim)
  foreach(t firmware_replay_test firmware_replay_hil_test firmware_faults_test
            firmware_serial_imu_replay_test firmware_replay_faults_test)
    add_dependencies(${t} dgsim)
  endforeach()
endif()
