# UBX codec: framer, decoders, encoders (docs/ubx.md).
list(APPEND DGKIT_COMMON_SOURCES src/ubx.cpp src/ubx_messages.cpp)
