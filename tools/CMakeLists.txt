# tools/: dgsim (issue 3) and the setup/test/demo/bench scripts.
include(${CMAKE_CURRENT_SOURCE_DIR}/dgsim/dgsim.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/dgsim/gnss/gnss.cmake OPTIONAL)
