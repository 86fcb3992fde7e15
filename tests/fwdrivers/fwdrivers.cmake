# GPIO input, trigger output and CAN drivers, status socket, sd_notify, systemd/udev files,
# libusb backend (issue 4; docs/dglogd.md, docs/hal.md).
dgkit_add_test(NAME fwdrivers_gpio_driver_test SOURCES fwdrivers/gpio_driver_test.cpp LIBS dgkit::firmware Threads::Threads LABELS unit TIMEOUT 120)
dgkit_add_test(NAME fwdrivers_usb_bulk_test SOURCES fwdrivers/usb_bulk_test.cpp LIBS dgkit::hal LABELS unit)
dgkit_add_test(NAME fwdrivers_status_socket_test SOURCES fwdrivers/status_socket_test.cpp LIBS dgkit::firmware Threads::Threads LABELS unit)
dgkit_add_test(NAME fwdrivers_sd_notify_test SOURCES fwdrivers/sd_notify_test.cpp LIBS dgkit::firmware LABELS unit)
dgkit_add_test(NAME fwdrivers_systemd_files_test SOURCES fwdrivers/systemd_files_test.cpp LIBS dgkit::firmware LABELS unit)
add_dependencies(fwdrivers_systemd_files_test dglogd)
dgkit_add_test(NAME fwdrivers_device_drivers_test SOURCES fwdrivers/device_drivers_test.cpp LIBS dgkit::firmware Threads::Threads LABELS unit)
