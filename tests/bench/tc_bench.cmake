# INS/GNSS speed: tightly coupled forward and TC + RTS over one hour (docs/performance.md,
# "INS/GNSS tightly coupled").
if(TARGET dgkit_ins AND TARGET dgkit_gnss)
  find_package(benchmark REQUIRED)
  add_executable(tc_bench bench/tc_bench.cpp)
  target_link_libraries(tc_bench PRIVATE dgkit::ins dgkit::gnss benchmark::benchmark)
endif()
