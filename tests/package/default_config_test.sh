#!/usr/bin/env bash
# The default /etc/dglogd/dglogd.toml of dgkit-payload (firmware/config/dglogd.toml):
#   default_config_test.sh SOURCE_DIR DGLOGD_COMMAND...
# 1. passes `dglogd --check-config` as shipped;
# 2. every commented setting ("#key = value", "#[table]") is valid once uncommented: all of them
#    together (with check_devices = false: the example device nodes do not exist here) pass, and
#    every table of docs/dglogd.md's configuration is in the example;
# 3. the check still refuses a bad value in it, naming the line and the key.
set -euo pipefail
src=$1
shift
dglogd=("$@")
default=$src/firmware/config/dglogd.toml
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

out=$("${dglogd[@]}" --check-config "$default" 2>&1) || { echo "FAIL: the default: $out"; exit 1; }
[ "$out" = "$default: ok" ] || { echo "FAIL: check-config said: $out"; exit 1; }

sed -E 's/^#([a-z_]+ =|\[)/\1/' "$default" | sed 's/^\[logger\]$/[logger]\ncheck_devices = false/' \
  >"$tmp/all.toml"
for table in '\[logger\]' '\[imu\]' '\[gnss\]' '\[\[gpio\]\]' '\[trigger_output\]' '\[can\]'; do
  grep -q "^$table\$" "$tmp/all.toml" || { echo "FAIL: no $table in the example"; exit 1; }
done
out=$("${dglogd[@]}" --check-config "$tmp/all.toml" 2>&1) || {
  echo "FAIL: the uncommented example: $out"
  exit 1
}

line=$(grep -n '^segment_max_mb = ' "$tmp/all.toml" | cut -d: -f1)
sed 's/^segment_max_mb = 256/segment_max_mb = 5000/' "$tmp/all.toml" >"$tmp/bad.toml"
if out=$("${dglogd[@]}" --check-config "$tmp/bad.toml" 2>&1); then
  echo "FAIL: segment_max_mb = 5000 passed"
  exit 1
fi
expected="dglogd: $tmp/bad.toml:$line:18: key 'logger.segment_max_mb': 5000 is out of range [1, 4096]"
[ "$out" = "$expected" ] || { echo "FAIL: said '$out', expected '$expected'"; exit 1; }
echo "PASS: the default and the uncommented example pass; a bad value is refused at line $line"
