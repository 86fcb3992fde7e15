# dgsim GNSS module tests (docs/dgsim.md §11).
if(TARGET dgsim_gnss)
  dgkit_add_test(NAME dgsim_gnss_models_test SOURCES dgsim_gnss/models_test.cpp
                 LIBS dgsim::gnss LABELS unit realdata)
  dgkit_add_test(NAME dgsim_gnss_lnav_test SOURCES dgsim_gnss/lnav_test.cpp
                 LIBS dgsim::gnss LABELS unit)
  dgkit_add_test(NAME dgsim_gnss_sim_test SOURCES dgsim_gnss/sim_test.cpp
                 LIBS dgsim::gnss LABELS unit)
  dgkit_add_test(NAME dgsim_gnss_rtklib_test SOURCES dgsim_gnss/rtklib_test.cpp
                 LIBS dgsim::gnss LABELS integration TIMEOUT 600)
endif()
