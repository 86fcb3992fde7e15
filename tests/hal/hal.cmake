dgkit_add_test(NAME hal_termios_stream_test SOURCES hal/termios_stream_test.cpp LIBS dgkit::hal util LABELS unit)
dgkit_add_test(NAME hal_device_backends_test SOURCES hal/device_backends_test.cpp LIBS dgkit::hal LABELS unit)
dgkit_add_test(NAME hal_sim_test SOURCES hal/sim_test.cpp LIBS dgkit::hal Threads::Threads LABELS unit)
