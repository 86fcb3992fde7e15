#!/usr/bin/env bash
# Cross-builds the payload part (common, hal, firmware: dglogd and its tests) for arm64 with
# Debian's crossbuild-essential-arm64 (cmake/toolchains/aarch64-linux-gnu.cmake; docs/packaging.md).
#   tools/build-arm64.sh [--test] [BUILD_DIR]     (BUILD_DIR default: build/arm64)
# --test then runs the tests under qemu-aarch64 (CTest's CROSSCOMPILING_EMULATOR), except the
# `slow` ones and the log recovery property tests (below). The replay tests run the host dgsim of the release preset, built first (its output
# does not depend on the machine that simulates it). Needs `tools/install-deps.sh --arm64`.
set -euo pipefail
cd "$(dirname "$0")/.."
run_tests=0
if [ "${1:-}" = "--test" ]; then
  run_tests=1
  shift
fi
build_dir=${1:-build/arm64}
jobs=${DGKIT_JOBS:-$(nproc)}

# The host dgsim (amd64) for the replay tests: the release preset's (built here), or
# DGKIT_HOST_DGSIM.
if [ -n "${DGKIT_HOST_DGSIM:-}" ]; then
  dgsim=$(realpath "$DGKIT_HOST_DGSIM")
else
  cmake --preset release >/dev/null
  cmake --build --preset release -j "$jobs" --target dgsim
  dgsim=$PWD/build/release/tools/dgsim
fi

launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
cmake -S . -B "$build_dir" -G Ninja \
  -DCMAKE_TOOLCHAIN_FILE="$PWD/cmake/toolchains/aarch64-linux-gnu.cmake" \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDGKIT_PAYLOAD_ONLY=ON -DDGKIT_BUILD_BENCHMARKS=OFF \
  -DDGKIT_DGSIM_EXECUTABLE="$dgsim" "${launcher[@]}" >/dev/null
cmake --build "$build_dir" -j "$jobs"

# The binary must be an arm64 one.
described=$(file -b "$build_dir/firmware/dglogd")
echo "build-arm64: $build_dir/firmware/dglogd: $described"
case "$described" in
  *"ARM aarch64"*) ;;
  *) echo "build-arm64: $build_dir/firmware/dglogd is not an ARM aarch64 binary" >&2; exit 1 ;;
esac

# Under qemu every instruction is emulated (10-30x slower than native here). Left out besides the
# `slow` tests: the log recovery property tests (LogRecovery.*: a cut at each of 4096 offsets,
# 7 min under qemu). They test byte-level logic that does not depend on the machine; they run
# natively in the main suite (and under the sanitizers). LogRecoveryDirected.* do run here.
if ((run_tests)); then
  ctest --test-dir "$build_dir" -j "$jobs" -LE slow -E '^LogRecovery\.' --output-on-failure
fi
