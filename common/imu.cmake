# IMU device codecs: ADIS16488 registers and the table-driven serial IMU frame engine
# (docs/imu-codecs.md). Layout files live in common/layouts/.
list(APPEND DGKIT_COMMON_SOURCES src/adis16488.cpp src/serial_imu_frame.cpp)
