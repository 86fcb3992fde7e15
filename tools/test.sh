#!/usr/bin/env bash
# Installs the dependencies, configures and builds the release preset, and runs the whole CTest
# suite. The exit code is the result. DGKIT_TEST_LABELS (a CTest -L regex) narrows the run.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh
jobs=$(nproc)
cmake --preset release >/dev/null
cmake --build --preset release -j "$jobs"
args=(--preset release -j "$jobs")
if [ -n "${DGKIT_TEST_LABELS:-}" ]; then args+=(-L "$DGKIT_TEST_LABELS"); fi
ctest "${args[@]}"

# Issue 14 (docs/robustness.md): the whole suite under ASan + UBSan and the firmware's threaded
# tests under TSan (tools/sanitize.sh), then a fuzz smoke run of every libFuzzer target
# (tools/fuzz.sh, DGKIT_FUZZ_SMOKE_S seconds each, default 15). DGKIT_TEST_LABELS skips both.
if [ -z "${DGKIT_TEST_LABELS:-}" ]; then
  SANITIZE_JOBS=$jobs tools/sanitize.sh asan tsan
  FUZZ_JOBS=$jobs tools/fuzz.sh "${DGKIT_FUZZ_SMOKE_S:-15}"
fi
