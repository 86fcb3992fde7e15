# Ground GNSS engine (docs/gnss.md): unit tests, real data against RTKLIB, the CLI.
if(TARGET dgkit_gnss)
  dgkit_add_test(NAME gnss_lnav_test SOURCES gnss/lnav_test.cpp LIBS dgkit::gnss LABELS unit)
  dgkit_add_test(NAME gnss_rinex_test SOURCES gnss/rinex_test.cpp LIBS dgkit::gnss LABELS unit)
  dgkit_add_test(NAME gnss_models_test SOURCES gnss/models_test.cpp LIBS dgkit::gnss LABELS unit)
  dgkit_add_test(NAME gnss_ubx_input_test SOURCES gnss/ubx_input_test.cpp LIBS dgkit::gnss LABELS unit)
  # Runs convbin and rnx2rtkp (Debian package rtklib) when installed.
  dgkit_add_test(NAME gnss_realdata_test SOURCES gnss/realdata_test.cpp LIBS dgkit::gnss
                 LABELS realdata TIMEOUT 120)
  # Runs the built dgkit binary.
  dgkit_add_test(NAME gnss_cli_test SOURCES gnss/cli_test.cpp
                 LIBS dgkit::gnss nlohmann_json::nlohmann_json LABELS integration realdata)
  add_dependencies(gnss_cli_test dgkit)
endif()
