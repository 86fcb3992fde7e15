#!/usr/bin/env bash
# Runs the dgsim binary (docs/dgsim.md): build/release/tools/dgsim, or $DGSIM_BIN.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
bin="${DGSIM_BIN:-$root/build/release/tools/dgsim}"
if [ ! -x "$bin" ]; then
  echo "dgsim.sh: $bin not built (cmake --preset release && cmake --build --preset release --target dgsim)" >&2
  exit 2
fi
exec "$bin" "$@"
