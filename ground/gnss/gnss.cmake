# Fragment of ground.cmake: the GNSS engine dgkit_gnss (docs/gnss.md). Uses common, Eigen and
# GeographicLib (geodesy).
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)
set(DGKIT_GNSS_DIR ${CMAKE_CURRENT_SOURCE_DIR}/gnss)
add_library(dgkit_gnss STATIC
  ${DGKIT_GNSS_DIR}/src/sat.cpp
  ${DGKIT_GNSS_DIR}/src/obs.cpp
  ${DGKIT_GNSS_DIR}/src/nav_store.cpp
  ${DGKIT_GNSS_DIR}/src/lnav.cpp
  ${DGKIT_GNSS_DIR}/src/ubx_input.cpp
  ${DGKIT_GNSS_DIR}/src/rinex_obs.cpp
  ${DGKIT_GNSS_DIR}/src/rinex_nav.cpp
  ${DGKIT_GNSS_DIR}/src/models.cpp
  ${DGKIT_GNSS_DIR}/src/spp.cpp
  ${DGKIT_GNSS_DIR}/src/solution_io.cpp
  ${DGKIT_GNSS_DIR}/src/lambda.cpp
  ${DGKIT_GNSS_DIR}/src/smoothing.cpp
  ${DGKIT_GNSS_DIR}/src/rtk.cpp)
add_library(dgkit::gnss ALIAS dgkit_gnss)
target_include_directories(dgkit_gnss PUBLIC ${DGKIT_GNSS_DIR}/include)
target_include_directories(dgkit_gnss PRIVATE ${GeographicLib_INCLUDE_DIRS})
target_link_libraries(dgkit_gnss PUBLIC dgkit::common Eigen3::Eigen PRIVATE ${GeographicLib_LIBRARIES})
# The CLI's `rinex` and `gnss` subcommands (cli/cmd_rinex.cpp, cli/cmd_gnss.cpp) use it.
if(TARGET dgkit)
  target_link_libraries(dgkit PRIVATE dgkit_gnss)
endif()
