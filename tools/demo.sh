#!/usr/bin/env bash
# The main job on an embedded default: installs the dependencies, builds the release preset and
# runs what exists end to end today (issue 2/3 stage):
#   1. dgsim simulates the short `smoke` flight (truth, device streams);
#   2. dgkit inspects a real u-blox L1 raw capture (RTKLIB's test data in ../shared/data) and the
#      simulated u-blox stream.
# Later issues grow this into flight -> log -> POS -> calibration -> DG. Output goes to out/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)" >/dev/null
bin=build/release
out=out/demo
rm -rf "$out"
mkdir -p "$out"

if [ -x "$bin/tools/dgsim" ]; then
  echo "== dgsim: the smoke flight (seed 1) -> $out/sim"
  "$bin/tools/dgsim" --preset smoke --seed 1 --out "$out/sim"
  ls "$out/sim" "$out/sim/truth"
  if [ -f "$out/sim/devices/ublox.ubx" ]; then
    echo "== dgkit ubx: the simulated u-blox stream"
    "$bin/ground/dgkit" ubx "$out/sim/devices/ublox.ubx"
  fi
fi

data="${DGKIT_DATA_DIR:-../shared/data}"
capture="$data/gnss/rtklib-ubx/ubx_20080526.ubx"
if [ -f "$capture" ]; then
  echo "== dgkit ubx: a real u-blox capture ($capture)"
  "$bin/ground/dgkit" ubx "$capture"
  "$bin/ground/dgkit" ubx "$capture" --dump | head -n 3
else
  echo "(no real capture at $capture: set DGKIT_DATA_DIR to the shared data folder)"
fi
echo "== done: outputs in $out/"
