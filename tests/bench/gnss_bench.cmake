# Ground GNSS throughput: RINEX, u-blox decoding, single point (docs/performance.md, "Ground GNSS
# (issue 5)").
if(TARGET dgkit_gnss)
  find_package(benchmark REQUIRED)
  add_executable(gnss_bench bench/gnss_bench.cpp)
  target_link_libraries(gnss_bench PRIVATE dgkit::gnss benchmark::benchmark)
  target_compile_definitions(gnss_bench PRIVATE DGKIT_DATA_DIR="${DGKIT_DATA_DIR}"
                                                DGKIT_BINARY_DIR="${PROJECT_BINARY_DIR}")
endif()
