#!/usr/bin/env bash
# Installs the dependencies, configures and builds the release preset, and runs the whole CTest
# suite. The exit code is the result. DGKIT_TEST_LABELS (a CTest -L regex) narrows the run.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh
jobs=$(nproc)
# The compiler cache (ccache, CMakeLists.txt): paths relative to this clone and the build
# directory not hashed, so that a fresh clone anywhere takes the objects an earlier build of the
# same sources stored (no test object carries an absolute path: tests/test_paths.hpp).
export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD}
export CCACHE_NOHASHDIR=${CCACHE_NOHASHDIR:-1}
cmake --preset release >/dev/null
cmake --build --preset release -j "$jobs"
args=(--preset release -j "$jobs")
if [ -n "${DGKIT_TEST_LABELS:-}" ]; then args+=(-L "$DGKIT_TEST_LABELS"); fi
ctest "${args[@]}"

# --- issue 14: the arm64 cross build and the firmware's tests under qemu-aarch64 ----------------
# (docs/packaging.md). After the main suite (a failure there stops the script first); not when
# DGKIT_TEST_LABELS narrows the run. Same job count as above.
if [ -z "${DGKIT_TEST_LABELS:-}" ]; then
  DGKIT_JOBS=$jobs tools/build-arm64.sh --test build/arm64
fi

# --- issue 14: sanitizers and the fuzz smoke run (docs/robustness.md) -----------------------------
# The whole suite under ASan + UBSan and the firmware's threaded tests under TSan
# (tools/sanitize.sh), then a fuzz smoke run of every libFuzzer target (tools/fuzz.sh,
# DGKIT_FUZZ_SMOKE_S seconds each, default 15; the asan stage built them). Part of every full run;
# DGKIT_CI_HARDEN=0 leaves them out (a quick local check; CI always runs them).
if [ -z "${DGKIT_TEST_LABELS:-}" ] && [ "${DGKIT_CI_HARDEN:-1}" != 0 ]; then
  SANITIZE_JOBS=$jobs tools/sanitize.sh asan tsan
  FUZZ_JOBS=$jobs tools/fuzz.sh "${DGKIT_FUZZ_SMOKE_S:-15}"
fi
