# The log format v1 (docs/log-format.md): CRC-32C, payloads, writer/reader, recovery properties.
dgkit_add_test(NAME log_crc32c_test SOURCES log/crc32c_test.cpp LIBS dgkit::common LABELS unit)
dgkit_add_test(NAME log_format_test SOURCES log/log_format_test.cpp LIBS dgkit::common
               LABELS unit)
dgkit_add_test(NAME log_writer_reader_test SOURCES log/log_writer_reader_test.cpp
               LIBS dgkit::common LABELS unit)
dgkit_add_test(NAME log_recovery_property_test SOURCES log/log_recovery_property_test.cpp
               LIBS dgkit::common LABELS unit TIMEOUT 300)
