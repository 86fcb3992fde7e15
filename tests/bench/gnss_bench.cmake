# Ground GNSS throughput: RINEX, u-blox decoding, single point (docs/performance.md, "Ground GNSS
# (issue 5)").
if(TARGET dgkit_gnss)
  find_package(benchmark REQUIRED)
  add_executable(gnss_bench bench/gnss_bench.cpp)
  target_link_libraries(gnss_bench PRIVATE dgkit::gnss dgkit_test_paths benchmark::benchmark)
endif()
