#!/bin/sh
# L1 kinematic RTK speed, dgkit vs RTKLIB's rnx2rtkp on the same input (docs/performance.md,
# "Ground GNSS (issue 5)", "L1 kinematic RTK"): dgsim's one-hour flight with a 10 Hz u-blox M8 rover
# and a 10 Hz base (tests/bench/rtk_one_hour.toml), the rover converted to RINEX 3.04 by
# `dgkit rinex`, both programs timed with /usr/bin/time, twice each.
#   tests/bench/rtk_speed.sh BUILD_DIR WORK_DIR
set -eu
B=${1:?build dir}; W=${2:?work dir}
S=$(dirname "$0")
mkdir -p "$W"
"$B/tools/dgsim" --scenario "$S/rtk_one_hour.toml" --out "$W/sim" >/dev/null
"$B/ground/dgkit" rinex "$W/sim/devices/ublox.ubx" -o "$W/rin" >/dev/null
POS=$(sed -n '/^\[base\]/,/^\[/s/^r_e_m = \[\(.*\)\]/\1/p' "$W/sim/truth/gnss.toml" | tr -d ' ')
X=$(echo "$POS" | cut -d, -f1); Y=$(echo "$POS" | cut -d, -f2); Z=$(echo "$POS" | cut -d, -f3)
for i in 1 2; do
  /usr/bin/time -f "dgkit    %e s wall %U s user %M KB" "$B/ground/dgkit" gnss --mode kinematic \
      --rover "$W/rin/ublox.obs" --base "$W/sim/base/base.obs" --base-pos "$X,$Y,$Z" \
      --nav "$W/sim/base/base.nav" -o "$W/dgkit.pos"
  # rnx2rtkp writes its progress to stderr: the time goes to a file.
  /usr/bin/time -o "$W/time.txt" -f "rnx2rtkp %e s wall %U s user %M KB" rnx2rtkp -x 0 -p 2 \
      -f 1 -e -r "$X" "$Y" "$Z" -o "$W/rtklib.pos" "$W/rin/ublox.obs" "$W/sim/base/base.obs" \
      "$W/sim/base/base.nav" 2>/dev/null
  cat "$W/time.txt"
done
for f in "$W/dgkit.pos" "$W/rtklib.pos"; do
  awk '!/^%/ {n++; if ($6 == 1) q1++} END {printf "%s: %d solutions, %d fixed\n", FILENAME, n, q1}' "$f"
done
