# dgsim GNSS module (docs/dgsim.md §11): ephemerides, observables, u-blox streams, base RINEX.
# Included by tools/dgsim/dgsim.cmake and by tools/CMakeLists.txt; defined once.
if(TARGET dgsim_gnss)
  return()
endif()
set(DGSIM_GNSS_DIR ${CMAKE_CURRENT_LIST_DIR})
add_library(dgsim_gnss STATIC
  ${DGSIM_GNSS_DIR}/src/nav.cpp
  ${DGSIM_GNSS_DIR}/src/models.cpp
  ${DGSIM_GNSS_DIR}/src/lnav.cpp
  ${DGSIM_GNSS_DIR}/src/receiver.cpp
  ${DGSIM_GNSS_DIR}/src/outputs.cpp
  ${DGSIM_GNSS_DIR}/src/gnss_sim.cpp)
add_library(dgsim::gnss ALIAS dgsim_gnss)
target_include_directories(dgsim_gnss PUBLIC ${DGSIM_GNSS_DIR}/include)
target_link_libraries(dgsim_gnss PUBLIC dgkit::common Eigen3::Eigen)
