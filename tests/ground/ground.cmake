dgkit_add_test(NAME io_stream_stats_test SOURCES ground/stream_stats_test.cpp LIBS dgkit::io LABELS unit)
