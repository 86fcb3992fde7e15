# Log writer, reader and CRC-32C throughput (docs/performance.md, "Log writer").
find_package(benchmark REQUIRED)
add_executable(log_writer_bench bench/log_writer_bench.cpp)
target_link_libraries(log_writer_bench PRIVATE dgkit::common benchmark::benchmark)
