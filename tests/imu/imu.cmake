# IMU device codecs (docs/imu-codecs.md).
dgkit_add_test(NAME imu_adis16488_test SOURCES imu/adis16488_test.cpp LIBS dgkit::common
               LABELS unit)
