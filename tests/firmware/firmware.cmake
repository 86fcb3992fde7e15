dgkit_add_test(NAME firmware_config_test SOURCES firmware/config_test.cpp LIBS dgkit::firmware LABELS unit)
dgkit_add_test(NAME dglogd_cli_test SOURCES firmware/dglogd_cli_test.cpp LABELS integration)
add_dependencies(dglogd_cli_test dglogd)
dgkit_add_test(NAME firmware_time_sync_test SOURCES firmware/time_sync_test.cpp LIBS dgkit::firmware LABELS unit)
