# Debian packages with CPack (DEB generator), docs/packaging.md:
#   dgkit-payload  dglogd, its systemd unit, sysusers/tmpfiles, udev rules, the default
#                  /etc/dglogd/dglogd.toml (a conffile), the MMQ-G layout, docs; amd64 and arm64
#   dgkit-ground   dgkit and dgsim with dgsim's data, the docs, man pages; amd64 (not in a
#                  payload-only build)
# `cpack --config BUILD/CPackConfig.cmake -B OUT` (or `cmake --build BUILD --target package`)
# writes dgkit-payload_VERSION-RELEASE_ARCH.deb and dgkit-ground_..._amd64.deb. The maintainer
# scripts are in packaging/deb/; tests/package/deb_root_test.sh installs, upgrades and purges the
# payload package in a fresh Debian 12 root.
set(DGKIT_PACKAGE_RELEASE "1" CACHE STRING "Debian revision of the packages (VERSION-RELEASE)")
set(DGKIT_DEB_DIR ${PROJECT_SOURCE_DIR}/packaging/deb)

# The default configuration goes to /etc/dglogd (an absolute destination, hence a component of
# its own: `cmake --install --component dglogd --prefix DIR` never writes to the machine's /etc).
# CPack stages everything below DESTDIR (CPACK_SET_DESTDIR), so packaging does not either.
# 0644 in the package (Debian's default for /etc); postinst makes it root:dglogd 0640.
install(FILES ${PROJECT_SOURCE_DIR}/firmware/config/dglogd.toml DESTINATION /etc/dglogd
        COMPONENT dglogd-config)
install(FILES ${PROJECT_SOURCE_DIR}/common/layouts/mmq-g.assumed.json
        DESTINATION share/dglogd/layouts COMPONENT dglogd)

# Debian's copyright and changelog for each package (/usr/share/doc/PACKAGE/).
function(dgkit_deb_doc package component)
  set(dir ${PROJECT_BINARY_DIR}/deb-doc/${package})
  file(MAKE_DIRECTORY ${dir})
  string(TIMESTAMP when "%a, %d %b %Y %H:%M:%S +0000" UTC)
  file(WRITE ${dir}/changelog.Debian
       "${package} (${PROJECT_VERSION}-${DGKIT_PACKAGE_RELEASE}) unstable; urgency=medium\n\n"
       "  * Built with CPack from the dgkit tree (docs/packaging.md).\n\n"
       " -- dgkit engineers <dgkit@example.org>  ${when}\n")
  execute_process(COMMAND gzip -9nf ${dir}/changelog.Debian)
  install(FILES ${DGKIT_DEB_DIR}/copyright ${dir}/changelog.Debian.gz
          DESTINATION share/doc/${package} COMPONENT ${component})
endfunction()
dgkit_deb_doc(dgkit-payload dglogd)
if(TARGET dgkit)
  dgkit_deb_doc(dgkit-ground ground)
endif()

# Man pages from the programs' --help and --version (Debian's help2man), when it is installed.
find_program(DGKIT_HELP2MAN help2man)
find_program(DGKIT_GZIP gzip)
set(DGKIT_MAN_PAGES "")
function(dgkit_man_page target section component description)
  if(NOT DGKIT_HELP2MAN OR NOT DGKIT_GZIP OR NOT TARGET ${target})
    return()
  endif()
  set(page ${PROJECT_BINARY_DIR}/man/${target}.${section})
  # The program is found through PATH, so that its usage line says `dgsim`, not the build path;
  # in a cross build help2man runs it through the emulator (qemu-aarch64) by its path.
  set(program ${target})
  if(CMAKE_CROSSCOMPILING AND CMAKE_CROSSCOMPILING_EMULATOR)
    list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " emulator)
    set(program "${emulator} $<TARGET_FILE:${target}>")
  endif()
  add_custom_command(
    OUTPUT ${page}.gz
    COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/man
    COMMAND ${CMAKE_COMMAND} -E env "PATH=$<TARGET_FILE_DIR:${target}>:$ENV{PATH}"
            ${DGKIT_HELP2MAN} --no-info --no-discard-stderr --section=${section}
            --version-string=${PROJECT_VERSION} --name=${description}
            --output=${page} ${program}
    COMMAND ${DGKIT_GZIP} -9nf ${page}
    DEPENDS ${target} VERBATIM)
  add_custom_target(${target}_man ALL DEPENDS ${page}.gz)
  # OPTIONAL: `cmake --install --component dglogd` in a tree where only some targets were built.
  install(FILES ${page}.gz DESTINATION share/man/man${section} COMPONENT ${component} OPTIONAL)
endfunction()
dgkit_man_page(dglogd 8 dglogd "dgkit onboard logger")

if(TARGET dgkit)
  install(TARGETS dgkit RUNTIME DESTINATION bin COMPONENT ground)
  file(GLOB DGKIT_DOCS ${PROJECT_SOURCE_DIR}/docs/*.md)
  install(FILES ${DGKIT_DOCS} ${PROJECT_SOURCE_DIR}/README.md DESTINATION share/doc/dgkit-ground
          COMPONENT ground)
  dgkit_man_page(dgkit 1 ground "dgkit ground suite for direct georeferencing")
  dgkit_man_page(dgsim 1 dgsim "dgkit flight simulator")
endif()

set(CPACK_PACKAGE_NAME dgkit)
set(CPACK_PACKAGE_VENDOR "dgkit")
set(CPACK_PACKAGE_CONTACT "dgkit engineers <dgkit@example.org>")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_GENERATOR DEB)
set(CPACK_SET_DESTDIR ON)
# With DESTDIR staging the prefix is CPACK_INSTALL_PREFIX (not the build's /usr/local).
set(CPACK_INSTALL_PREFIX /usr)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
# Stripped binaries, as Debian ships them (the build tree keeps its debug info); CMAKE_STRIP is
# aarch64-linux-gnu-strip in the cross build.
set(CPACK_STRIP_FILES ON)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_GROUPING ONE_PER_GROUP)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_RELEASE ${DGKIT_PACKAGE_RELEASE})
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_COMPRESSION_TYPE gzip)
if(CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_PROCESSOR STREQUAL "aarch64")
  set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE arm64)
endif()

set(CPACK_COMPONENTS_ALL dglogd dglogd-config)
if(TARGET dgkit)
  list(APPEND CPACK_COMPONENTS_ALL ground dgsim)
endif()

# dgkit-payload
set(CPACK_DEBIAN_PAYLOAD_PACKAGE_NAME dgkit-payload)
set(CPACK_DEBIAN_PAYLOAD_DESCRIPTION
    "dgkit onboard logger (dglogd) for the UAV payload computer
dglogd records the payload's IMU (ADIS16488 or a serial IMU), u-blox GNSS
receiver, PPS, camera triggers and hot-shoe feedback with kernel timestamps
into crash-safe .dglog segments. With its hardened systemd unit, sysusers.d
and tmpfiles.d entries (the dglogd user, /var/lib/dglogd), udev rules for the
device nodes and a commented default configuration /etc/dglogd/dglogd.toml.")
# systemd-sysusers and systemd-tmpfiles (postinst) are in Debian 12's systemd package.
set(CPACK_DEBIAN_PAYLOAD_PACKAGE_DEPENDS "systemd")
set(CPACK_DEBIAN_PAYLOAD_PACKAGE_RECOMMENDS "udev")
set(CPACK_DEBIAN_PAYLOAD_PACKAGE_CONTROL_EXTRA
    ${DGKIT_DEB_DIR}/payload/conffiles ${DGKIT_DEB_DIR}/payload/postinst
    ${DGKIT_DEB_DIR}/payload/prerm ${DGKIT_DEB_DIR}/payload/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)

# dgkit-ground
set(CPACK_DEBIAN_GROUND_PACKAGE_NAME dgkit-ground)
set(CPACK_DEBIAN_GROUND_DESCRIPTION
    "dgkit ground suite and flight simulator
dgkit turns dglogd logs into a smoothed position-and-orientation trajectory
(GNSS RTK, INS/GNSS), calibrates lever arm, boresight and exposure delay over
a control field (bundle adjustment) and georeferences every image directly;
dgsim simulates whole flights and writes the truth. With the documentation
and man pages.")
# dgkit report draws its plots with gnuplot and renders the page in headless Chromium.
set(CPACK_DEBIAN_GROUND_PACKAGE_RECOMMENDS "gnuplot-nox, chromium, fonts-dejavu-core, rtklib")

include(CPack)
cpack_add_component_group(payload)
cpack_add_component_group(ground)
cpack_add_component(dglogd GROUP payload)
cpack_add_component(dglogd-config GROUP payload)
if(TARGET dgkit)
  cpack_add_component(ground GROUP ground)
  cpack_add_component(dgsim GROUP ground)
endif()
