# dglogd replay cost per IMU sample (docs/performance.md, "dglogd replay").
find_package(benchmark REQUIRED)
add_executable(replay_bench bench/replay_bench.cpp)
target_link_libraries(replay_bench PRIVATE dgkit::firmware benchmark::benchmark)
