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
