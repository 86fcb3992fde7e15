#!/usr/bin/env bash
# The generated seed corpora of the fuzz targets (tools/fuzz.sh; docs/robustness.md): small
# slices of a dgsim smoke flight (build/release's dgsim) and of the real data (../shared/data),
# each file prefixed with the target's kind byte ('0' + k, tests/fuzz/*_fuzz.cpp). Made once into
# BIN/seeds/<target> (BIN = the fuzz build dir); nothing here is committed. Missing inputs are
# skipped with a line.
#   tools/fuzz_seeds.sh BIN
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:?usage: tools/fuzz_seeds.sh BIN}
out=$bin/seeds
[ -f "$out/.done" ] && exit 0
rm -rf "$out"
mkdir -p "$out"
data=${DGKIT_DATA_DIR:-../shared/data}

# seed TARGET KIND FILE [BYTES]: the kind byte, then the first BYTES (default 8192) of FILE.
seed() {
  local t=$1 k=$2 f=$3 n=${4:-8192}
  [ -f "$f" ] || { echo "fuzz_seeds: no $f, skipped" >&2; return 0; }
  mkdir -p "$out/$t"
  { printf '%s' "$k"; head -c "$n" "$f"; } >"$out/$t/$k-$(basename "$f")"
}
# raw TARGET FILE [BYTES]: the first BYTES of FILE, no kind byte (ubx_fuzz's first byte is the
# chunk size).
raw() {
  local t=$1 f=$2 n=${3:-8192}
  [ -f "$f" ] || { echo "fuzz_seeds: no $f, skipped" >&2; return 0; }
  mkdir -p "$out/$t"
  head -c "$n" "$f" >"$out/$t/$(basename "$f")"
}

# Real data: u-blox streams, RINEX, RTKLIB .pos.
for f in "$data"/gnss/gpsd/*.log "$data"/gnss/*/*.ubx; do
  raw ubx_fuzz "$f" 8192
  seed gnss_fuzz 2 "$f" 16384
done
for f in "$data"/gnss/*/*.05o "$data"/gnss/rtklib-ubx/*.obs; do seed gnss_fuzz 0 "$f" 16384; done
for f in "$data"/gnss/*/*.05n "$data"/gnss/*/*.nav; do seed gnss_fuzz 1 "$f" 16384; done
for f in "$data"/gnss/*/*.pos; do
  seed gnss_fuzz 3 "$f" 4096
  seed pos_fuzz 0 "$f" 4096
done
for f in common/layouts/*.json; do raw imu_serial_fuzz "$f"; done
seed photo_fuzz 4 tests/photo/data/dbat_sxb/w-op0-with-orient-pmexport.txt 8192

# Logs: log_fuzz_seeds writes small valid logs.
[ -x "$bin/tests/log_fuzz_seeds" ] && "$bin/tests/log_fuzz_seeds" "$out/log_reader_fuzz" >/dev/null

# A dgsim smoke flight (the release build's dgsim: tools/test.sh builds it before the fuzz smoke;
# DGSIM=path to use another).
sim=$bin/seed-sim
dgsim=${DGSIM:-build/release/tools/dgsim}
if [ -x "$dgsim" ]; then
  [ -f "$sim/scenario.toml" ] || "$dgsim" --preset smoke --out "$sim" >/dev/null
  raw ubx_fuzz "$sim/devices/ublox.ubx" 8192
  seed gnss_fuzz 2 "$sim/devices/ublox.ubx" 16384
  seed gnss_fuzz 0 "$sim/base/base.obs" 16384
  seed gnss_fuzz 1 "$sim/base/base.nav" 16384
  seed photo_fuzz 0 "$sim/photo/camera.toml"
  seed photo_fuzz 1 "$sim/photo/measurements.csv" 4096
  seed photo_fuzz 2 "$sim/photo/points.csv" 4096
  seed pos_fuzz 5 "$sim/payload.toml"
  seed pos_fuzz 6 "$sim/photo/frame.toml"
  seed calib_fuzz 2 "$sim/images.csv" 4096
else
  echo "fuzz_seeds: no $dgsim, the dgsim seeds are skipped (made on a later run)" >&2
fi
if [ -f "$sim/scenario.toml" ]; then touch "$out/.done"; fi
