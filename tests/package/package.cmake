# Packaging (docs/packaging.md): the default configuration, and the dgkit-payload .deb installed,
# upgraded and purged in a fresh Debian 12 root.
# The default /etc/dglogd/dglogd.toml and its commented examples pass the built dglogd's check
# (through qemu in the arm64 cross build).
add_test(NAME package_default_config
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package/default_config_test.sh ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CROSSCOMPILING_EMULATOR} $<TARGET_FILE:dglogd>)
set_tests_properties(package_default_config PROPERTIES LABELS unit)
# The .deb in a debootstrap root (root only; the root tarball is cached in ~/.cache/dgkit, the
# first run makes it). amd64 build only: it runs the build's dgsim and dgkit too.
if(NOT CMAKE_CROSSCOMPILING AND TARGET dgkit AND TARGET dgsim)
  add_test(NAME package_deb_root
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package/deb_root_test.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(package_deb_root PROPERTIES LABELS "package;integration" TIMEOUT 1200
                       SKIP_RETURN_CODE 77 RESOURCE_LOCK dgkit_deb_root)
endif()
