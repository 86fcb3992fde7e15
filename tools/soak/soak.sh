#!/usr/bin/env bash
# Issue 14 soak (docs/robustness.md, "Soak"): a HOURS-long flight with the ADIS16488 at its full
# 2460 Hz and a u-blox M8 at 10 Hz, replayed through dglogd with faults on a schedule (every hour:
# a 30 s u-blox unplug, a 4 kB garbage burst on its UART, 5 minutes without PPS, 5 minutes of a
# nearly full disk; SIGHUP every 15 s of wall time), the daemon's memory sampled every 0.2 s, then
# the ground chain (dgkit info, rinex, gnss, pos) on the result and a summary (summary.json).
# Usage: tools/soak/soak.sh HOURS OUT_DIR [BIN_DIR]     (BIN_DIR default build/release)
set -euo pipefail
hours=$1 out=$2
root=$(cd "$(dirname "$0")/../.." && pwd)
bin=${3:-$root/build/release}
mkdir -p "$out"
out=$(cd "$out" && pwd)

# The flight: one-hour.toml's 6 km x 5 km block (15 lines, 3589 s) widened HOURS times.
width=$(python3 -c "print(5000.0 * $hours)")
cat >"$out/flight.toml" <<TOML
# tools/soak/soak.sh: the soak flight ($hours h)
preset = "UAV-ADIS-300"
name = "soak-${hours}h"
[flight]
block_length_m = 6000.0
block_width_m = $width
[imu]
dec_rate = 0                # 2460 Hz
[gnss]
receiver = "ublox-m8"
rate_hz = 10.0
[output]
trajectory_decimation = 246 # truth at 10 Hz
imu_csv = false             # 2.4 GB/h of SI samples nothing downstream reads
TOML

python3 - "$hours" >"$out/faults.toml" <<'PY'
import sys
hours = float(sys.argv[1])
print("# tools/soak/soak.sh: faults every hour of the flight (docs/dglogd.md, \"Replay faults\")")
h = 0
while h * 3600 + 3000 < hours * 3600:
    t = h * 3600
    print(f"""
[[fault]]
kind = "gnss_unplug"
at_s = {t + 600}.0
duration_s = 30.0

[[fault]]
kind = "gnss_garbage"
at_s = {t + 1200}.5
bytes = 4096
seed = {h + 1}

[[fault]]
kind = "pps_lost"
at_s = {t + 1800}.0
duration_s = 300.0

[[fault]]
kind = "disk_low"
at_s = {t + 2700}.0
duration_s = 300.0
free_mb = 300""")
    h += 1
PY

echo "soak: dgsim ${hours} h" >&2
if ! grep -q "Exit status: 0" "$out/dgsim.time" 2>/dev/null; then
  rm -rf "$out/sim"
  /usr/bin/time -v "$bin/tools/dgsim" --scenario "$out/flight.toml" --out "$out/sim" \
    >"$out/dgsim.txt" 2>"$out/dgsim.time"
fi

echo "soak: dglogd --replay with faults" >&2
rm -rf "$out/log" "$out/run_start_ms"
/usr/bin/time -v "$bin/firmware/dglogd" --replay "$out/sim" --out "$out/log" \
  --faults "$out/faults.toml" >"$out/dglogd.txt" 2>"$out/dglogd.time" &
tpid=$!
# dglogd is the child of time(1); at load it may take longer than one look to appear.
dpid=
for _ in $(seq 100); do
  sleep 0.1
  dpid=$(pgrep -P "$tpid" dglogd || true)
  [ -n "$dpid" ] || kill -0 "$tpid" 2>/dev/null || break
  [ -z "$dpid" ] || break
done
[ -n "$dpid" ] || { wait "$tpid" || true; echo "soak: dglogd did not start (dglogd.time):" >&2;
                    head -n 3 "$out/dglogd.time" >&2; exit 1; }
echo "t_wall_ms,rss_kib" >"$out/rss.csv"
hups=0
t0=$(date +%s%N)
last_hup=$t0
while kill -0 "$dpid" 2>/dev/null; do
  now=$(date +%s%N)
  rss=$(awk '/^VmRSS/ {print $2}' "/proc/$dpid/status" 2>/dev/null || true)
  if [ -n "$rss" ]; then echo "$(((now - t0) / 1000000)),$rss" >>"$out/rss.csv"; fi
  if [ ! -f "$out/run_start_ms" ] && compgen -G "$out/log/*.dglog" >/dev/null; then
    echo $(((now - t0) / 1000000)) >"$out/run_start_ms"
  fi
  if ((now - last_hup > 15000000000)); then
    if kill -HUP "$dpid" 2>/dev/null; then hups=$((hups + 1)); fi
    last_hup=$now
  fi
  sleep 0.2
done
wait "$tpid"
echo "soak: replay exit 0, $hups SIGHUP sent" >&2

echo "soak: ground chain" >&2
dgkit=$bin/ground/dgkit
"$dgkit" info "$out/log" --json "$out/info.json" >"$out/info.txt"
"$dgkit" dump "$out/log" | grep -E '"type":"(note|clock_sync)"' >"$out/notes.jsonl" || true
"$dgkit" rinex "$out/log" -o "$out/rinex" --json "$out/rinex.json" >/dev/null
obs=$(ls "$out"/rinex/*.obs | head -n 1)
base=$(sed -n 's/^r_e_m = \[\(.*\)\]/\1/p' "$out/sim/truth/gnss.toml" | head -n 1 | tr -d ' ')
/usr/bin/time -v "$dgkit" gnss --mode kinematic --rover "$obs" --base "$out/sim/base/base.obs" \
  --base-pos "$base" --nav "$out/sim/base/base.nav" -o "$out/kinematic.pos" \
  --json "$out/gnss.json" >/dev/null 2>"$out/gnss.time"
# dgkit pos holds the IMU samples (~0.7 GB per hour at 2460 Hz, plus the log reading's ~0.7 GB)
# and the POS; --output-rate 50 keeps the POS small (docs/pos.md, "Output rate"). It runs when
# the machine has the memory: MemAvailable > 1.6 GB per hour + 2 GB (docs/robustness.md, "Soak").
avail_kib=$(awk '/^MemAvailable/ {print $2}' /proc/meminfo)
need_kib=$(python3 -c "print(int((1.6 * $hours + 2) * 1024 * 1024))")
if ((avail_kib > need_kib)); then
  /usr/bin/time -v "$dgkit" pos "$out/log" --payload "$out/sim/payload.toml" \
    --lc "$out/kinematic.pos" --no-smooth --output-rate 50 -o "$out/pos.bin" \
    --json "$out/pos.json" >/dev/null 2>"$out/pos.time"
else
  echo "soak: dgkit pos not run: $((need_kib >> 20)) GB needed, $((avail_kib >> 20)) GB available" >&2
  rm -f "$out/pos.time"
fi

python3 "$root/tools/soak/losses.py" "$out" >"$out/losses.json" || echo "soak: a loss outside the fault windows (losses.json)" >&2

python3 - "$out" "$hups" <<'PY'
import json, re, sys
out, hups = sys.argv[1], int(sys.argv[2])
def maxrss(f):
    m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", open(f).read())
    return int(m.group(1)) if m else None
def wall(f):
    m = re.search(r"Elapsed \(wall clock\) time .*: (\S+)", open(f).read())
    p = [float(x) for x in m.group(1).split(":")]
    return p[-1] + 60 * p[-2] + (3600 * p[-3] if len(p) > 2 else 0)
rss = [tuple(map(float, l.split(","))) for l in open(out + "/rss.csv").read().split("\n")[1:] if l]
info = json.load(open(out + "/info.json"))
notes = [json.loads(l) for l in open(out + "/notes.jsonl")]
texts = [n["payload"].get("text", "") for n in notes if n["type"] == "note"]
holdovers = sum(1 for n in notes if n["type"] == "clock_sync" and "pps_lost" in n["payload"].get("flags", []))
faults = open(out + "/faults.toml").read()
# Memory after warm-up: the replay loads its whole input first (the RSS climbs), then the log
# opens (run_start_ms) and the drivers run; the warm-up is the first 10 % of the run after that.
run_start = float(open(out + "/run_start_ms").read())
run_end = rss[-1][0]
warm_end = run_start + 0.1 * (run_end - run_start)
steady = [r for r in rss if r[0] >= warm_end]
summary = {
    "hours": float(open(out + "/flight.toml").read().split("(")[1].split(" h")[0]),
    "log_duration_s": info.get("duration_s"),
    "records": info.get("records"),
    "faults": {k: faults.count(f'kind = "{k}"') for k in ["gnss_unplug", "gnss_garbage", "pps_lost", "disk_low"]},
    "sighup_sent": hups,
    "notes": {
        "device_lost": sum("device lost" in t for t in texts),
        "reconnected": sum("reconnected after" in t for t in texts),
        "garbage": sum("outside UBX frames" in t for t in texts),
        "disk_nearly_full": sum("disk nearly full" in t for t in texts),
        "disk_back": sum("disk space back" in t for t in texts),
        "sighup": sum(t.startswith("SIGHUP:") for t in texts),
        "sequence_gap": sum("sequence gap" in t for t in texts),
    },
    "clock_sync_pps_lost": holdovers,
    "dglogd_wall_s": wall(out + "/dglogd.time"),
    "dglogd_max_rss_kib": maxrss(out + "/dglogd.time"),
    "rss_samples": len(rss),
    "run_start_wall_ms": run_start,
    "warmup_end_wall_ms": warm_end,
    "rss_growth_after_warmup_kib": (max(r[1] for r in steady) - steady[0][1]) if steady else None,
    "rss_after_warmup_kib": {"first": steady[0][1] if steady else None,
                              "max": max(r[1] for r in steady) if steady else None,
                              "last": steady[-1][1] if steady else None},
    "dgsim_wall_s": wall(out + "/dgsim.time") if __import__("os").path.exists(out + "/dgsim.time") else None,
    "dgsim_max_rss_kib": maxrss(out + "/dgsim.time") if __import__("os").path.exists(out + "/dgsim.time") else None,
    "gnss_wall_s": wall(out + "/gnss.time"),
    "pos_wall_s": wall(out + "/pos.time") if __import__("os").path.exists(out + "/pos.time") else "not run",
    "pos_max_rss_kib": maxrss(out + "/pos.time") if __import__("os").path.exists(out + "/pos.time") else None,
}
summary["losses"] = json.load(open(out + "/losses.json"))
json.dump(summary, open(out + "/summary.json", "w"), indent=1)
print(json.dumps(summary, indent=1))
PY
