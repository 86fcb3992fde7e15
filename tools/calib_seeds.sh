#!/usr/bin/env bash
# Issue 13 must-show 1b: the rigorous calibration's σ is honest. Runs tools/calib_chain.sh (the
# real chain: dgsim → dglogd --replay → dgkit rinex/gnss/pos/ba/events → calibrate) for seeds
# FIRST..LAST and tests the normalized errors against the truth (docs/accuracy.md,
# "Calibration"): per seed χ² = eᵀ C⁻¹ e over the 7 parameters (C the rigorous 7 × 7 covariance),
# their sum against χ²(7·N) at 95 % (two-sided), and per parameter the RMS of e/σ.
# Usage: tools/calib_seeds.sh BIN_DIR OUT_DIR FIRST LAST [SCENARIO]
# Seeds already run are kept; RECALIBRATE=1 reruns only their calibrate step; CALIBRATE_ARGS adds
# options to every calibrate step (e.g. CALIBRATE_ARGS="--eop-correlation-s 0").
set -euo pipefail
bin=$1 out=$2 first=$3 last=$4
scenario=${5:-$(dirname "$0")/../tests/calib/data/calibration-no-turn-outages.toml}
mkdir -p "$out"
for seed in $(seq "$first" "$last"); do
  if [ -f "$out/seed$seed/calibrate.json" ] && [ "${RECALIBRATE:-0}" = 1 ]; then
    # shellcheck disable=SC2086
    CALIB_ONLY=1 "$(dirname "$0")/calib_chain.sh" "$bin" "$out/seed$seed" "$seed" "$scenario" \
      ${CALIBRATE_ARGS:-} 2>>"$out/seed$seed.log" || echo "seed $seed: calibrate failed" >&2
  elif [ ! -f "$out/seed$seed/calibrate.json" ]; then
    # shellcheck disable=SC2086
    "$(dirname "$0")/calib_chain.sh" "$bin" "$out/seed$seed" "$seed" "$scenario" \
      ${CALIBRATE_ARGS:-} 2>"$out/seed$seed.log" || echo "seed $seed: chain failed (see $out/seed$seed.log)" >&2
  fi
done
python3 - "$out" "$first" "$last" <<'PY'
import json, math, os, re, sys
out, first, last = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
def inv(a):
    n = len(a); m = [row[:] + [float(i == j) for j in range(n)] for i, row in enumerate(a)]
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(m[r][c])); m[c], m[p] = m[p], m[c]
        d = m[c][c]; m[c] = [v / d for v in m[c]]
        for r in range(n):
            if r != c:
                f = m[r][c]; m[r] = [x - f * y for x, y in zip(m[r], m[c])]
    return [row[n:] for row in m]
def chi2_quantile(p, k):  # Wilson-Hilferty
    z = {0.025: -1.959964, 0.975: 1.959964}[p]
    return k * (1 - 2 / (9 * k) + z * math.sqrt(2 / (9 * k))) ** 3
names = ["x", "y", "z", "omega", "phi", "kappa", "dt"]
rows, total, n = [], 0.0, 0
# Must-show 1's bars: Δt within 1 ms, lever arm within 3 cm, boresight within 0.01° per angle.
within = {"dt": 0, "lever": 0, "bore": 0, "omega": 0, "phi": 0, "kappa": 0, "all": 0}
sumsq = [0.0] * 7; maxabs = [0.0] * 7; err_abs = {k: [] for k in names}
for seed in range(first, last + 1):
    d = os.path.join(out, "seed%d" % seed)
    try:
        j = json.load(open(os.path.join(d, "calibrate.json")))
    except OSError:
        print("seed %d: no calibrate.json" % seed); continue
    # The truth in the POS's body frame, the accelerometer triad frame (docs/dgsim.md §9,
    # tests/dgsim_triad_frame.hpp): dgsim's truth/imu.toml gives the mounting there.
    m = open(os.path.join(d, "sim/truth/mounting.toml")).read()
    im = open(os.path.join(d, "sim/truth/imu.toml")).read()
    vec = lambda text, key: [float(v) for v in
                             re.search(r"^%s = \[(.*)\]" % key, text, re.M).group(1).split(",")]
    lever = vec(im, "camera_lever_arm_accel_triad_m")
    bore = vec(im, "boresight_accel_triad_deg")
    dt = float(re.search(r"exposure_delay_s = (.*)", m).group(1))
    r = j["methods"]["rigorous"]
    est = r["lever_arm_b_m"] + [math.radians(v) for v in r["boresight_deg"]] + [r["dt_s"]]
    tru = lever + [math.radians(v) for v in bore] + [dt]
    e = [a - b for a, b in zip(est, tru)]
    C = [r["covariance"][7 * i:7 * i + 7] for i in range(7)]
    Ci = inv(C)
    chi2 = sum(e[i] * Ci[i][k] * e[k] for i in range(7) for k in range(7))
    total += chi2; n += 1
    ok_dt = abs(e[6]) <= 1e-3
    ok_lever = all(abs(v) <= 0.03 for v in e[0:3])
    ok_angle = [abs(math.degrees(v)) <= 0.01 for v in e[3:6]]
    within["dt"] += ok_dt; within["lever"] += ok_lever; within["bore"] += all(ok_angle)
    for name, ok in zip(("omega", "phi", "kappa"), ok_angle): within[name] += ok
    within["all"] += ok_dt and ok_lever and all(ok_angle)
    for i in range(7):
        z = e[i] / math.sqrt(C[i][i]); sumsq[i] += z * z; maxabs[i] = max(maxabs[i], abs(z))
        err_abs[names[i]].append(abs(e[i]) * (180 / math.pi if 3 <= i < 6 else 1))
    t = j["methods"]["traditional"]; p = j["methods"]["paper"]
    print("seed %2d chi2_7 %6.2f  dt %+.5f s  lever %+.4f %+.4f %+.4f m  bore %+.4f %+.4f %+.4f deg"
          "  outliers %d  trad x-err %+.3f  paper x-err %+.3f dt %.4f  warn %s" % (
          seed, chi2, e[6], e[0], e[1], e[2], *(math.degrees(v) for v in e[3:6]),
          len(r["outliers"]), t["lever_arm_b_m"][0] - lever[0], p["lever_arm_b_m"][0] - lever[0],
          p["dt_s"], j["observability"]["warning"]))
if n:
    lo, hi = chi2_quantile(0.025, 7 * n), chi2_quantile(0.975, 7 * n)
    print("seeds %d: sum chi2 %.1f, chi2(%d) 95%% interval [%.1f, %.1f]: %s" % (
        n, total, 7 * n, lo, hi, "PASS" if lo <= total <= hi else "FAIL"))
    for i in range(7):
        print("  %-6s rms(e/sd) %.2f  max|e/sd| %.2f  max|e| %.5f %s" % (
            names[i], math.sqrt(sumsq[i] / n), maxabs[i], max(err_abs[names[i]]),
            "deg" if 3 <= i < 6 else ("s" if i == 6 else "m")))
    print("within the bars (of %d seeds): dt 1 ms %d, lever arm 3 cm (every axis) %d, boresight "
          "0.01 deg (every angle) %d (omega %d, phi %d, kappa %d), all three %d" % (
          n, within["dt"], within["lever"], within["bore"], within["omega"], within["phi"],
          within["kappa"], within["all"]))
PY
