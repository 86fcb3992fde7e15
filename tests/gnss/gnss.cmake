# Ground GNSS engine (docs/gnss.md): unit tests, real data against RTKLIB, the CLI.
if(TARGET dgkit_gnss)
  dgkit_add_test(NAME gnss_lnav_test SOURCES gnss/lnav_test.cpp LIBS dgkit::gnss LABELS unit)
  dgkit_add_test(NAME gnss_rinex_test SOURCES gnss/rinex_test.cpp LIBS dgkit::gnss LABELS unit)
  dgkit_add_test(NAME gnss_models_test SOURCES gnss/models_test.cpp LIBS dgkit::gnss LABELS unit)
endif()
