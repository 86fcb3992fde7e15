#!/usr/bin/env bash
# The main job on an embedded default (issue 13): one payload, two simulated flights, the whole
# chain from the payload's log to georeferenced images verified on check points.
#   1. dgsim flies the payload twice (tools/dgsim/scenarios/demo-*.toml; same IMU unit and
#      mounting): a calibration flight over the control field and the UAV-ADIS-300 mission;
#   2. per flight: dglogd --replay (the logger on the simulated devices) → dgkit rinex → dgkit
#      gnss (L1 kinematic RTK against the simulated base) → dgkit pos (INS/GNSS + RTS smoother) →
#      dgkit events (GPS time of every trigger / hot-shoe edge) → dgkit match (images ↔ events,
#      with misfires and test shots);
#   3. dgkit ba: the calibration images' EOPs from the control points and tie points;
#   4. dgkit calibrate: lever arm, boresight, exposure delay (traditional, paper's, rigorous);
#   5. dgkit georef: the mission's EOPs from POS + calibration, no ground control; dgkit verify:
#      the check points intersected from them (and from the true EOPs: the floor);
#   6. dgkit report: the HTML page and its JSON.
# Prints Table 1 (calibration) and Table 2 (DG on check points) with the simulation's truth, and
# the report's path. Every output is left in out/demo/. Builds only what it runs.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)" --target dgsim dglogd dgkit >/dev/null
bin=build/release
dgkit=$bin/ground/dgkit
out=out/demo
rm -rf "$out"
mkdir -p "$out"
t_start=$(date +%s)

# One flight: simulate, log, and everything up to the images matched to their events.
fly() {
  local name=$1 scenario=$2 seed=$3 d=$out/$1
  mkdir -p "$d"
  echo "== $name: dgsim ($scenario, seed $seed) -> dglogd --replay -> rinex, gnss, pos, events, match"
  "$bin/tools/dgsim" --scenario "$scenario" --seed "$seed" --out "$d/sim" >"$d/dgsim.txt"
  "$bin/firmware/dglogd" --replay "$d/sim" --out "$d/log" >"$d/dglogd.txt"
  "$dgkit" info "$d/log" --json "$d/info.json" >"$d/info.txt"
  "$dgkit" rinex "$d/log" -o "$d/rinex" --json "$d/rinex.json" >/dev/null 2>&1
  local obs base
  obs=$(ls "$d"/rinex/*.obs | head -n 1)
  base=$(sed -n 's/^r_e_m = \[\(.*\)\]/\1/p' "$d/sim/truth/gnss.toml" | head -n 1 | tr -d ' ')
  "$dgkit" gnss --mode kinematic --rover "$obs" --base "$d/sim/base/base.obs" --base-pos "$base" \
    --nav "$d/sim/base/base.nav" -o "$d/kinematic.pos" --json "$d/kinematic.json"
  "$dgkit" pos "$d/log" --payload "$d/sim/payload.toml" --lc "$d/kinematic.pos" \
    -o "$d/pos.bin" --csv "$d/pos.csv" --json "$d/pos.json"
  "$dgkit" events "$d/log" --no-dr -o "$d/events.csv" --json "$d/events.json"
  "$dgkit" match --images "$d/sim/images.csv" --events "$d/events.csv" \
    -o "$d/image_events.csv" --json "$d/match.json"
}

fly calibration tools/dgsim/scenarios/demo-calibration.toml 1
fly mission tools/dgsim/scenarios/demo-mission.toml 2

c=$out/calibration
m=$out/mission
echo "== calibration: dgkit ba (control and tie points) -> dgkit calibrate"
"$dgkit" ba --camera "$c/sim/photo/camera.toml" --measurements "$c/sim/photo/measurements.csv" \
  --points "$c/sim/photo/points.csv" -o "$c/ba" --json "$c/ba.json" >"$c/ba.txt" 2>"$c/ba.err"
grep -E '^(sigma0|check)' "$c/ba/report.txt" | head -n 3 || true
"$dgkit" calibrate --pos "$c/pos.bin" --image-events "$c/image_events.csv" --eops "$c/ba/eops.csv" \
  --ba-json "$c/ba.json" --frame "$c/sim/photo/frame.toml" --payload "$c/sim/payload.toml" \
  --flight "$c/log" -o "$out/calibration.toml" --json "$out/calibrate.json" \
  --table "$out/table1.txt" >"$out/calibrate.txt"
echo
echo "Table 1: system calibration from the calibration flight"
cat "$out/table1.txt"
echo "truth (dgsim, $c/sim/truth/mounting.toml):"
grep -E '^(camera_lever_arm_b_m|boresight_deg|exposure_delay_s) ' "$c/sim/truth/mounting.toml" |
  sed 's/^/  /'
echo "  in the accelerometer triad frame the POS is in (what the calibration finds; truth/imu.toml):"
grep -E '^(camera_lever_arm_accel_triad_m|boresight_accel_triad_deg) ' "$c/sim/truth/imu.toml" |
  sed 's/^/  /'
echo

echo "== mission: dgkit georef (POS + calibration, no ground control) -> dgkit verify"
"$dgkit" georef --pos "$m/pos.bin" --image-events "$m/image_events.csv" \
  --calibration "$out/calibration.toml" --frame "$m/sim/photo/frame.toml" \
  --camera "$m/sim/photo/camera.toml" -o "$m/dg" --json "$out/georef.json" >"$m/georef.txt"
# The floor: the same check points intersected from the true EOPs of the simulation.
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) k[$i] = i;
                   print "image_id,x_m,y_m,z_m,omega_deg,phi_deg,kappa_deg"; next }
         { print $k["image_id"] "," $k["e_m"] "," $k["n_m"] "," $k["u_m"] "," $k["omega_deg"] "," \
                 $k["phi_deg"] "," $k["kappa_deg"] }' "$m/sim/truth/eops.csv" >"$m/true_eops.csv"
echo
echo "Table 2: direct georeferencing of the mission's check points"
"$dgkit" verify "$m/dg/eops.csv" --camera "$m/sim/photo/camera.toml" \
  --measurements "$m/sim/photo/measurements.csv" --points "$m/sim/photo/points.csv" \
  --floor-eops "$m/true_eops.csv" --name "UAV-ADIS-300" --json "$out/verify.json"
echo

echo "== dgkit report"
"$dgkit" report --pos "$m/pos.bin" --calibrate "$out/calibrate.json" --verify "$out/verify.json" \
  --eops "$m/dg/eops.csv" --points "$m/sim/photo/points.csv" --frame "$m/sim/photo/frame.toml" \
  --title "dgkit demo: calibration flight + UAV-ADIS-300 mission" \
  -o "$out/report.html" --json "$out/report.json"
echo "report: $out/report.html (JSON: $out/report.json)"
echo "== done in $(($(date +%s) - t_start)) s after the build: outputs in $out/"
