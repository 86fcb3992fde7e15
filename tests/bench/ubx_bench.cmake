# UBX framing and decoding throughput (docs/performance.md, "UBX framing and decoding").
find_package(benchmark REQUIRED)
add_executable(ubx_bench bench/ubx_bench.cpp)
target_link_libraries(ubx_bench PRIVATE dgkit::common dgkit_test_paths benchmark::benchmark)
