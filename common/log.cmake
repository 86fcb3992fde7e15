# The dgkit log format v1 (docs/log-format.md): CRC-32C, format and payloads, writer, reader.
list(APPEND DGKIT_COMMON_SOURCES src/crc32c.cpp src/log_format.cpp src/log_writer.cpp
     src/log_reader.cpp)
