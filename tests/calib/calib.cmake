# ground/calib (docs/calib.md).
dgkit_add_test(NAME calib_files_test SOURCES calib/files_test.cpp LIBS dgkit::calib LABELS unit)
dgkit_add_test(NAME calib_image_match_test SOURCES calib/image_match_test.cpp LIBS dgkit::calib
               LABELS unit)
dgkit_add_test(NAME calib_image_match_chain_test SOURCES calib/image_match_chain_test.cpp
               LIBS dgkit::common nlohmann_json::nlohmann_json LABELS integration)
add_dependencies(calib_image_match_chain_test dgsim dglogd dgkit)
# The three estimators on exact synthetic geometry, observability, outliers, bad input.
dgkit_add_test(NAME calib_calibrate_test SOURCES calib/calibrate_test.cpp
               LIBS dgkit::calib nlohmann_json::nlohmann_json LABELS unit)
if(TARGET dgkit)
  # Runs the built dgkit binary on synthetic files (bad input, exit codes).
  dgkit_add_test(NAME calib_calibrate_cli_test SOURCES calib/calibrate_cli_test.cpp
                 LIBS dgkit::calib dgkit::photo dgkit::pos nlohmann_json::nlohmann_json
                 LABELS integration)
  add_dependencies(calib_calibrate_cli_test dgkit)
endif()
if(TARGET dgkit AND TARGET dgsim AND TARGET dglogd)
  # Issue 13 must-show 1: dgsim calibration flight through the whole chain (tools/calib_chain.sh).
  dgkit_add_test(NAME calib_calibrate_chain_test SOURCES calib/calibrate_chain_test.cpp
                 LIBS dgkit::common Eigen3::Eigen nlohmann_json::nlohmann_json LABELS integration slow TIMEOUT 600)
  add_dependencies(calib_calibrate_chain_test dgkit dgsim dglogd)
  # Issue 13 must-show 3 through dgsim: one heading warns, two speeds separate Δt (~40 s).
  dgkit_add_test(NAME calib_observability_chain_test SOURCES calib/observability_chain_test.cpp
                 LIBS nlohmann_json::nlohmann_json LABELS integration TIMEOUT 300)
  add_dependencies(calib_observability_chain_test dgkit dgsim dglogd)
endif()
