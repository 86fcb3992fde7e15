# UBX framing and decoding throughput (docs/performance.md, "UBX framing and decoding").
find_package(benchmark REQUIRED)
add_executable(ubx_bench bench/ubx_bench.cpp)
target_link_libraries(ubx_bench PRIVATE dgkit::common benchmark::benchmark)
target_compile_definitions(ubx_bench PRIVATE DGKIT_DATA_DIR="${DGKIT_DATA_DIR}")
