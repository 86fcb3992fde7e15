#!/usr/bin/env bash
# Times dgsim on a preset or a scenario file (default: the 10-minute UAV-ADIS-300 flight) with
# /usr/bin/time -v; prints wall and CPU time and peak memory.
# Usage: tools/dgsim/bench.sh [PRESET|FILE.toml] [RUNS]
# DGSIM_BIN selects the binary (default build/release/tools/dgsim). Figures: docs/performance.md.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
bin="${DGSIM_BIN:-$root/build/release/tools/dgsim}"
preset="${1:-UAV-ADIS-300}"
runs="${2:-3}"
out="$(mktemp -d /tmp/dgsim-bench.XXXXXX)"
trap 'rm -rf "$out"' EXIT
for i in $(seq 1 "$runs"); do
  if [ -f "$preset" ]; then what=(--scenario "$preset"); else what=(--preset "$preset"); fi
  /usr/bin/time -v "$bin" "${what[@]}" --seed "$i" --out "$out/run$i" 2>"$out/time$i.txt" >/dev/null
  wall=$(grep -F "Elapsed (wall clock)" "$out/time$i.txt" | awk '{print $NF}')
  rss=$(grep -F "Maximum resident set size" "$out/time$i.txt" | awk '{print $NF}')
  cpu=$(grep -F "User time" "$out/time$i.txt" | awk '{print $NF}')
  summary=$(grep -F "dgsim:" "$out/time$i.txt" | sed 's/ -> .*//')
  echo "run $i: wall $wall, user ${cpu} s, max RSS ${rss} KiB, output $(du -sh "$out/run$i" | cut -f1) — $summary"
  rm -rf "$out/run$i"
done
