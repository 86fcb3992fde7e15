# Ground GNSS engine (docs/gnss.md): unit tests, real data against RTKLIB, the CLI.
if(TARGET dgkit_gnss)
  dgkit_add_test(NAME gnss_lnav_test SOURCES gnss/lnav_test.cpp LIBS dgkit::gnss LABELS unit)
  dgkit_add_test(NAME gnss_rinex_test SOURCES gnss/rinex_test.cpp LIBS dgkit::gnss LABELS unit)
  dgkit_add_test(NAME gnss_models_test SOURCES gnss/models_test.cpp LIBS dgkit::gnss LABELS unit)
  dgkit_add_test(NAME gnss_ubx_input_test SOURCES gnss/ubx_input_test.cpp LIBS dgkit::gnss LABELS unit)
  # Runs convbin and rnx2rtkp (Debian package rtklib) when installed.
  dgkit_add_test(NAME gnss_realdata_test SOURCES gnss/realdata_test.cpp LIBS dgkit::gnss
                 LABELS realdata TIMEOUT 120)
  # u-blox 8 RXM-SFRBX on a real capture against convbin's ephemeris; runs the built dgkit binary.
  dgkit_add_test(NAME gnss_sfrbx_realdata_test SOURCES gnss/sfrbx_realdata_test.cpp
                 LIBS dgkit::gnss LABELS realdata)
  add_dependencies(gnss_sfrbx_realdata_test dgkit)
  # Runs the built dgkit binary.
  dgkit_add_test(NAME gnss_cli_test SOURCES gnss/cli_test.cpp
                 LIBS dgkit::gnss nlohmann_json::nlohmann_json GeographicLib::GeographicLib
                 LABELS integration realdata)
  add_dependencies(gnss_cli_test dgkit)
endif()

# libFuzzer target for the RINEX readers and the u-blox decoder (docs/gnss.md). Clang only, opt-in:
#   CXX=clang++ CC=clang cmake -S . -B build/gnss-fuzz -G Ninja -DDGKIT_FUZZ=ON
#   cmake --build build/gnss-fuzz --target gnss_fuzz
#   build/gnss-fuzz/tests/gnss_fuzz CORPUS_DIR -max_total_time=60 -max_len=100000
# The GNSS sources are compiled into the target so they carry the fuzzer's instrumentation.
if(DGKIT_FUZZ AND CMAKE_CXX_COMPILER_ID MATCHES "Clang" AND TARGET dgkit_gnss)
  if(CMAKE_CXX_FLAGS MATCHES "fuzzer-no-link")
    # The `fuzz` preset instruments the whole tree (tools/fuzz.sh): the library is enough.
    add_executable(gnss_fuzz gnss/gnss_fuzz.cpp)
    target_link_libraries(gnss_fuzz PRIVATE dgkit::gnss)
  else()
    get_target_property(DGKIT_GNSS_FUZZ_SOURCES dgkit_gnss SOURCES)
    add_executable(gnss_fuzz gnss/gnss_fuzz.cpp ${DGKIT_GNSS_FUZZ_SOURCES})
    target_include_directories(gnss_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/ground/gnss/include)
    target_link_libraries(gnss_fuzz PRIVATE dgkit::common Eigen3::Eigen GeographicLib::GeographicLib)
  endif()
  target_compile_options(gnss_fuzz PRIVATE -fsanitize=fuzzer,address,undefined
                                           -fno-sanitize-recover=all)
  target_link_options(gnss_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
endif()

# Issue 5 part 2 (RTK): LAMBDA integer least squares.
if(TARGET dgkit_gnss)
  dgkit_add_test(NAME gnss_lambda_test SOURCES gnss/lambda_test.cpp LIBS dgkit::gnss LABELS unit)
  dgkit_add_test(NAME gnss_smoothing_test SOURCES gnss/smoothing_test.cpp LIBS dgkit::gnss LABELS unit)
  dgkit_add_test(NAME gnss_solution_io_test SOURCES gnss/solution_io_test.cpp LIBS dgkit::gnss LABELS unit)
endif()
# Issue 5 part 2 (RTK): DGPS / L1 RTK on the GEONET pair against RTKLIB (runs rnx2rtkp if installed).
if(TARGET dgkit_gnss)
  dgkit_add_test(NAME gnss_rtk_test SOURCES gnss/rtk_test.cpp LIBS dgkit::gnss
                 LABELS realdata TIMEOUT 120)
endif()
# RTK on dgsim's smoke flight (runs the dgsim binary; the antenna truth).
if(TARGET dgkit_gnss AND TARGET dgsim)
  dgkit_add_test(NAME gnss_rtk_sim_test SOURCES gnss/rtk_sim_test.cpp LIBS dgkit::gnss
                 LABELS integration TIMEOUT 120)
  add_dependencies(gnss_rtk_sim_test dgsim)
endif()
# RTK after the turns of dgsim's calibration preset through dglogd --replay and dgkit rinex/gnss,
# rnx2rtkp beside it when installed.
if(TARGET dgkit AND TARGET dgsim AND TARGET dglogd)
  dgkit_add_test(NAME gnss_rtk_chain_test SOURCES gnss/rtk_chain_test.cpp LIBS dgkit::gnss
                 LABELS integration TIMEOUT 120)
  add_dependencies(gnss_rtk_chain_test dgsim dglogd dgkit)
endif()
# Issue 9 part 2: RTKLIB .pos files in every layout rnx2rtkp writes (runs rnx2rtkp if installed).
if(TARGET dgkit_gnss)
  dgkit_add_test(NAME gnss_pos_layouts_test SOURCES gnss/pos_layouts_test.cpp LIBS dgkit::gnss
                 LABELS realdata TIMEOUT 120)
endif()
# Issue 9 part 3: nan/inf in any numeric RINEX field is refused with file, line and field.
if(TARGET dgkit_gnss)
  dgkit_add_test(NAME gnss_rinex_finite_test SOURCES gnss/rinex_finite_test.cpp LIBS dgkit::gnss
                 LABELS unit realdata)
  add_dependencies(gnss_rinex_finite_test dgkit)
endif()
# Issue 9: rinex and gnss salvage a log segment with a damaged header (runs dgsim, dglogd, dgkit).
if(TARGET dgkit_gnss)
  dgkit_add_test(NAME gnss_log_salvage_test SOURCES gnss/log_salvage_test.cpp LIBS dgkit::common
                 LABELS integration)
  add_dependencies(gnss_log_salvage_test dgkit dgsim dglogd)
endif()
