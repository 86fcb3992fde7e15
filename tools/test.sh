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

# --- issue 14: the arm64 cross build and the firmware's tests under qemu-aarch64 ----------------
# (docs/packaging.md). After the main suite (a failure there stops the script first); not when
# DGKIT_TEST_LABELS narrows the run. Same job count as above.
if [ -z "${DGKIT_TEST_LABELS:-}" ]; then
  DGKIT_JOBS=$jobs tools/build-arm64.sh --test build/arm64
fi
