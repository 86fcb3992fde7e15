# Fragment of ground.cmake: the GNSS engine dgkit_gnss (docs/gnss.md).
dgkit_add_module(gnss
  SOURCES src/sat.cpp src/obs.cpp src/nav_store.cpp src/lnav.cpp src/ubx_input.cpp
          src/rinex_obs.cpp src/rinex_nav.cpp src/models.cpp src/spp.cpp src/solution_io.cpp
          src/dd_model.cpp src/lambda.cpp src/smoothing.cpp src/rtk.cpp src/job.cpp
  PUBLIC_LIBS Eigen3::Eigen
  PRIVATE_LIBS GeographicLib::GeographicLib)
