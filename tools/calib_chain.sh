#!/usr/bin/env bash
# One calibration flight through the real chain (docs/calib.md §7): dgsim → dglogd --replay →
# dgkit rinex / gnss kinematic → dgkit pos → dgkit ba → dgkit events → dgkit match → dgkit
# calibrate. Usage: tools/calib_chain.sh BIN_DIR OUT_DIR SEED [PRESET] [extra calibrate args...]
# BIN_DIR is a build tree (build/release). Prints each step's wall time on stderr; leaves every
# output in OUT_DIR (calibrate.json, cal.toml, table.txt).
set -euo pipefail
bin=$1 out=$2 seed=$3 preset=${4:-calibration}
shift 3; [ $# -gt 0 ] && shift
dgsim=$bin/tools/dgsim dglogd=$bin/firmware/dglogd dgkit=$bin/ground/dgkit
step() { local name=$1; shift; local t0; t0=$(date +%s.%N)
  "$@" >"$out/$name.stdout" 2>"$out/$name.stderr" || { echo "calib_chain: $name failed:" >&2;
    tail -5 "$out/$name.stderr" >&2; exit 1; }
  echo "calib_chain: $name $(echo "$(date +%s.%N) - $t0" | bc) s" >&2; }
# CALIB_ONLY=1: rerun only the calibrate step on an existing OUT_DIR.
if [ "${CALIB_ONLY:-0}" != 1 ]; then
rm -rf "$out"; mkdir -p "$out"
if [[ $preset == *.toml ]]; then
  step dgsim "$dgsim" --scenario "$preset" --seed "$seed" --out "$out/sim"
else
  step dgsim "$dgsim" --preset "$preset" --seed "$seed" --out "$out/sim"
fi
step dglogd "$dglogd" --replay "$out/sim" --out "$out/log"
step rinex "$dgkit" rinex "$out/log" -o "$out/rinex"
obs=$(ls "$out"/rinex/*.obs | head -n 1)
base=$(sed -n 's/^r_e_m = \[\(.*\)\]/\1/p' "$out/sim/truth/gnss.toml" | head -n 1 | tr -d ' ')
step gnss "$dgkit" gnss --mode kinematic --rover "$obs" --base "$out/sim/base/base.obs" \
  --base-pos "$base" --nav "$out/sim/base/base.nav" -o "$out/kinematic.pos"
step pos "$dgkit" pos "$out/log" --payload "$out/sim/payload.toml" --lc "$out/kinematic.pos" \
  -o "$out/pos.bin" --csv "$out/pos.csv" --csv-rate 10
step ba "$dgkit" ba --camera "$out/sim/photo/camera.toml" \
  --measurements "$out/sim/photo/measurements.csv" --points "$out/sim/photo/points.csv" \
  -o "$out/ba" --json "$out/ba.json"
step events "$dgkit" events "$out/log" -o "$out/events.csv"
# Image events: the images of the card (sim/images.csv: EXIF times on the camera clock) matched to
# the log's trigger / hot-shoe edges by dgkit match (docs/calib.md §8): misfires, test shots and
# lost images of the real presets are listed in match.json and left out.
step match "$dgkit" match --images "$out/sim/images.csv" --events "$out/events.csv" \
  -o "$out/image_events.csv" --json "$out/match.json"
fi
step calibrate "$dgkit" calibrate --pos "$out/pos.bin" --image-events "$out/image_events.csv" \
    --eops "$out/ba/eops.csv" --ba-json "$out/ba.json" --frame "$out/sim/photo/frame.toml" \
    --payload "$out/sim/payload.toml" -o "$out/cal.toml" --json "$out/calibrate.json" \
    --table "$out/table.txt" --flight "$out/log" "$@"
