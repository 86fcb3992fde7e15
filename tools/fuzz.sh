#!/usr/bin/env bash
# Builds the libFuzzer targets (the `fuzz` preset: clang, ASan + UBSan, build/fuzz) and runs each
# for SECONDS, one after the other (docs/robustness.md, "Fuzzing").
#   tools/fuzz.sh SECONDS [TARGET...]      (default: every target)
# Each target starts from its corpus build/fuzz/corpus/<target> (kept: later runs accumulate),
# the committed seeds tests/fuzz/seeds/<target>, and seeds cut from a dgsim flight and the real
# data of ../shared/data (build/fuzz/seeds/<target>, made once). Prints per target: seconds,
# executions, cov and ft (libFuzzer's final figures), new corpus units, and the crash file if one
# was found (the run of that target stops there; the script exits 1 at the end). The fuzzer's
# own output is in build/fuzz/logs/<target>.log. FUZZ_JOBS (default 2) is the build's -j.
# Under FUZZ_NICE=1 the fuzzers run under `nice -n 19` (long runs on a shared machine).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ $# -lt 1 ] || ! [[ $1 =~ ^[0-9]+$ ]]; then
  echo "usage: tools/fuzz.sh SECONDS [TARGET...]" >&2
  exit 2
fi
seconds=$1
shift
all=(ubx_fuzz log_reader_fuzz gnss_fuzz imu_serial_fuzz config_fuzz photo_fuzz pos_fuzz calib_fuzz)
targets=("$@")
((${#targets[@]} > 0)) || targets=("${all[@]}")
for t in "${targets[@]}"; do
  [[ " ${all[*]} " == *" $t "* ]] || { echo "fuzz.sh: unknown target '$t' (${all[*]})" >&2; exit 2; }
done

bin=build/fuzz
if [ "${FUZZ_NO_BUILD:-0}" != 1 ]; then  # FUZZ_NO_BUILD=1: run what is built (another build runs)
  cmake --preset fuzz >/dev/null
  cmake --build --preset fuzz -j "${FUZZ_JOBS:-2}" --target "${targets[@]}" log_fuzz_seeds \
    >"$bin/fuzz-build.log" 2>&1 || { tail -n 30 "$bin/fuzz-build.log" >&2; exit 1; }
fi

# Generated seeds (not committed): slices of a short dgsim flight and of the real data.
tools/fuzz_seeds.sh "$bin"

declare -A max_len=([gnss_fuzz]=65536 [log_reader_fuzz]=65536 [ubx_fuzz]=16384)
mkdir -p "$bin/logs" "$bin/crashes"
printf '%-16s %8s %12s %7s %7s %6s  %s\n' target seconds executions cov ft new crash
status=0
for t in "${targets[@]}"; do
  corpus=$bin/corpus/$t
  mkdir -p "$corpus"
  dirs=("$corpus")
  for d in "tests/fuzz/seeds/$t" "$bin/seeds/$t"; do [ -d "$d" ] && dirs+=("$d"); done
  log=$bin/logs/$t.log
  rc=0
  nice=()
  [ "${FUZZ_NICE:-0}" = 1 ] && nice=(nice -n 19)
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1 \
    "${nice[@]}" "$bin/tests/$t" "${dirs[@]}" -max_total_time="$seconds" -max_len="${max_len[$t]:-16384}" \
    -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$bin/crashes/$t-" \
    >"$log" 2>&1 || rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  secs=$(grep -Eo '^#[0-9]+.*cov: [0-9]+ ft: [0-9]+' "$log" | tail -n 1)
  cov=$(sed -E 's/.*cov: ([0-9]+).*/\1/' <<<"$secs")
  ft=$(sed -E 's/.*ft: ([0-9]+).*/\1/' <<<"$secs")
  new=$(sed -n 's/^stat::new_units_added: *//p' "$log" | tail -n 1)
  took=$(sed -n 's/.*Done [0-9]* runs in \([0-9]*\) second.*/\1/p' "$log" | tail -n 1)
  crash=-
  if ((rc != 0)); then
    crash=$(sed -n 's/.*Test unit written to \(.*\)$/\1/p' "$log" | tail -n 1)
    crash=${crash:-"exit $rc (see $log)"}
    status=1
  fi
  printf '%-16s %8s %12s %7s %7s %6s  %s\n' "$t" "${took:-?}" "${execs:-?}" "${cov:-?}" "${ft:-?}" \
    "${new:-?}" "$crash"
done
exit $status
