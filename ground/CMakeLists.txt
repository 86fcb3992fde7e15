# ground/: library modules (io gnss ins pos photo calib dg report) and the dgkit CLI.
include(${CMAKE_CURRENT_SOURCE_DIR}/ground.cmake OPTIONAL)
