dgkit_add_test(NAME io_stream_stats_test SOURCES ground/stream_stats_test.cpp LIBS dgkit::io LABELS unit)
dgkit_add_test(NAME cli_log_test SOURCES ground/cli_log_test.cpp LIBS dgkit::common LABELS integration)
add_dependencies(cli_log_test dgkit)
