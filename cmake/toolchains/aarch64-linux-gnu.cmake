# Cross build for the payload computer (64-bit ARM, Debian 12 arm64), with Debian's
# crossbuild-essential-arm64 and the arm64 -dev packages installed through multiarch
# (tools/install-deps.sh --arm64; docs/packaging.md). Use with -DDGKIT_PAYLOAD_ONLY=ON:
# the ground suite and dgsim are not built for arm64 (tools/build-arm64.sh does both).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(DGKIT_TARGET_TRIPLET aarch64-linux-gnu)

set(CMAKE_C_COMPILER ${DGKIT_TARGET_TRIPLET}-gcc)
set(CMAKE_CXX_COMPILER ${DGKIT_TARGET_TRIPLET}-g++)
# Debian multiarch: the arm64 libraries are in /usr/lib/aarch64-linux-gnu, the headers in /usr/include
# (shared with amd64) and /usr/include/aarch64-linux-gnu. With the library architecture set, CMake
# searches lib/aarch64-linux-gnu and never the amd64 lib/x86_64-linux-gnu.
set(CMAKE_LIBRARY_ARCHITECTURE ${DGKIT_TARGET_TRIPLET})
set(CMAKE_FIND_ROOT_PATH /usr/${DGKIT_TARGET_TRIPLET})

# pkg-config sees only the arm64 .pc files (and the architecture-independent ones).
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/${DGKIT_TARGET_TRIPLET}/pkgconfig:/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")

# CTest runs the arm64 test programs (and gtest_discover_tests lists their tests) through
# qemu-user. The tests start the dglogd they built through the same emulator
# (tests/cli_runner.hpp TargetCommand): without binfmt_misc the kernel cannot run an arm64 ELF.
# The dynamic loader: the multiarch libc6:arm64's (/lib/ld-linux-aarch64.so.1, installed with the
# arm64 -dev packages) with `-L /`, so that it matches the libc the arm64 libraries bring. The
# loader of libc6-arm64-cross (-L /usr/aarch64-linux-gnu) is another Debian revision of glibc
# (2.36-8cross1 against 2.36-9+deb12u15 here): mixing the two hangs every pthread_create.
find_program(DGKIT_QEMU_AARCH64 qemu-aarch64)
if(DGKIT_QEMU_AARCH64)
  if(EXISTS /lib/ld-linux-aarch64.so.1)
    set(CMAKE_CROSSCOMPILING_EMULATOR ${DGKIT_QEMU_AARCH64} -L /)
  else()
    set(CMAKE_CROSSCOMPILING_EMULATOR ${DGKIT_QEMU_AARCH64} -L /usr/${DGKIT_TARGET_TRIPLET})
  endif()
endif()
