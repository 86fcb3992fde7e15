# u-blox receiver emulator (hal) and dglogd's u-blox driver (firmware): docs/hal.md "u-blox
# emulator", docs/dglogd.md "u-blox driver".
dgkit_add_test(NAME ublox_emulator_test SOURCES ublox/ublox_emulator_test.cpp
               LIBS dgkit::hal Threads::Threads LABELS unit)
dgkit_add_test(NAME ublox_driver_sim_test SOURCES ublox/ublox_driver_sim_test.cpp
               LIBS dgkit::firmware Threads::Threads LABELS unit)
dgkit_add_test(NAME ublox_realdata_test SOURCES ublox/ublox_realdata_test.cpp
               LIBS dgkit::firmware Threads::Threads LABELS realdata)
# Issue 4 must-show 2: real serial on a pty pair, real time (about 4 s).
dgkit_add_test(NAME ublox_pty_test SOURCES ublox/ublox_pty_test.cpp
               LIBS dgkit::firmware Threads::Threads LABELS integration TIMEOUT 60)
# No allocation per frame on the driver's hot path (a counting operator new).
dgkit_add_test(NAME ublox_alloc_test SOURCES ublox/ublox_alloc_test.cpp
               LIBS dgkit::firmware Threads::Threads LABELS unit)
