dgkit_add_test(NAME hal_termios_stream_test SOURCES hal/termios_stream_test.cpp LIBS dgkit::hal util LABELS unit)
