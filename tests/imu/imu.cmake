# IMU device codecs (docs/imu-codecs.md).
dgkit_add_test(NAME imu_adis16488_test SOURCES imu/adis16488_test.cpp LIBS dgkit::common
               LABELS unit)
dgkit_add_test(NAME imu_serial_frame_test SOURCES imu/serial_imu_frame_test.cpp LIBS dgkit::common
               LABELS unit)
