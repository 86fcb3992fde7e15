# Fragment of ground.cmake: sources of the io module (paths relative to ground/).
list(APPEND DGKIT_GROUND_IO_SOURCES io/stream_stats.cpp)
