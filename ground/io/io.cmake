# Fragment of ground.cmake: sources of the io module (paths relative to ground/).
list(APPEND DGKIT_GROUND_IO_SOURCES io/stream_stats.cpp io/log_summary.cpp)
# UBX captures (docs/ubx.md): file → framer → summary, for `dgkit ubx`.
list(APPEND DGKIT_GROUND_IO_SOURCES io/ubx_summary.cpp)
