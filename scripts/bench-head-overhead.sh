#!/usr/bin/env bash
# Head overhead: the demo study run by `cafesim run` (a head and 2 local worker processes over
# gRPC on loopback) against the same jobs run in one process on 2 rayon threads with no head
# (`cafesim run --in-process`). Both write the same sled store from scratch; runs alternate so that
# both see the same machine load. Prints each run's wall time and the median throughput ratio.
#
# Usage: scripts/bench-head-overhead.sh [RUNS]     (default 5 runs of each)
set -euo pipefail
RUNS="${1:-5}"
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$REPO"
cargo build --release -q -p cafesim-head
BIN="${CARGO_TARGET_DIR:-$REPO/target}/release/cafesim"
STUDY=studies/demo.toml
JOBS=$("$BIN" plan "$STUDY" --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["variants"])')
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
time_run() { # args: label, extra args...
  local d="$TMP/$1-$RANDOM"
  local t0 t1
  t0=$(date +%s.%N)
  "$BIN" run "$STUDY" --data "$d" --workers 2 "${@:2}" >/dev/null 2>&1
  t1=$(date +%s.%N)
  python3 -c "print(f'{$t1-$t0:.3f}')"
}
grpc=(); inproc=()
for i in $(seq 1 "$RUNS"); do
  g=$(time_run grpc); p=$(time_run inproc --in-process)
  grpc+=("$g"); inproc+=("$p")
  echo "run $i: head + 2 workers ${g} s, in-process ${p} s"
done
python3 - "$JOBS" "${grpc[*]}" "${inproc[*]}" <<'PY'
import statistics, sys
jobs = int(sys.argv[1])
g = [float(x) for x in sys.argv[2].split()]
p = [float(x) for x in sys.argv[3].split()]
mg, mp = statistics.median(g), statistics.median(p)
print(f"median: head + 2 workers {mg:.2f} s ({jobs/mg:.0f} jobs/s), in-process {mp:.2f} s ({jobs/mp:.0f} jobs/s)")
print(f"throughput ratio (distributed / in-process): {mp/mg:.2f}")
PY
