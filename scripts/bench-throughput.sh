#!/usr/bin/env bash
# Job throughput of `cafesim run` on a study (default: the demo), each run from an empty store:
#   in-process on 1 thread, in-process on 2 threads, and a head with 2 local worker processes
#   (`cafesim run --workers 2`, gRPC on loopback);
# with BASELINE_CAFESIM set, the same three runs of that binary too, interleaved round by round so
# both builds see the same machine load. Prints every run, the medians over the rounds and the
# ratios (distributed / in-process on 2 threads; this build / the baseline).
#
# Usage: scripts/bench-throughput.sh [ROUNDS]          (default 5)
# Environment: BASELINE_CAFESIM (a cafesim binary to compare with), CAFESIM (the binary measured;
# default: build and use target/release/cafesim), STUDY (default studies/demo.toml), WORKERS
# (threads and workers of the parallel runs, default 2).
set -euo pipefail
ROUNDS="${1:-5}"
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$REPO"
if [ -z "${CAFESIM:-}" ]; then
  cargo build --release -q -p cafesim-head
  CAFESIM="${CARGO_TARGET_DIR:-$REPO/target}/release/cafesim"
fi
STUDY="${STUDY:-studies/demo.toml}"
WORKERS="${WORKERS:-2}"
echo "date $(date -u +%FT%TZ)  nproc $(nproc)  load $(cut -d' ' -f1-3 /proc/loadavg)  rev $(git rev-parse --short HEAD 2>/dev/null || echo '?')"
echo "cpu $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//')"
echo "study $STUDY, $ROUNDS rounds; measured: $CAFESIM${BASELINE_CAFESIM:+; baseline: $BASELINE_CAFESIM}"
if pgrep -x rustc >/dev/null; then
  echo "warning: rustc is running: the figures are those of a loaded machine" >&2
fi
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
exec python3 - "$CAFESIM" "${BASELINE_CAFESIM:-}" "$STUDY" "$ROUNDS" "$WORKERS" "$TMP" <<'PY'
import re, statistics, subprocess, sys, time

new, base, study, rounds, workers, tmp = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4]), sys.argv[5], sys.argv[6]
modes = [
    ("in-process 1 thread", ["--in-process", "--workers", "1"]),
    (f"in-process {workers} threads", ["--in-process", "--workers", workers]),
    (f"head + {workers} workers", ["--workers", workers]),
]
# The rate the command prints: jobs run over the time of the job phase (store open and export aside).
RATE = [re.compile(r"\(([0-9.]+) jobs/s, [0-9.]+ cycles/s\)"),  # in-process
        re.compile(r"in [0-9.]+ s, ([0-9.]+) jobs/s\)")]          # head
JOBS = [re.compile(r"ran (\d+) jobs"), re.compile(r"\((\d+) by this run")]
runs = {}
n = 0

def run(binary, label, args):
    global n
    n += 1
    data = f"{tmp}/run{n}"
    t0 = time.monotonic()
    p = subprocess.run([binary, "run", study, "--data", data, *args], capture_output=True, text=True)
    wall = time.monotonic() - t0
    if p.returncode != 0:
        sys.exit(f"{binary} run {study} {' '.join(args)} failed:\n{p.stdout}{p.stderr}")
    rate = next((float(m.group(1)) for r in RATE if (m := r.search(p.stdout))), None)
    jobs = next((int(m.group(1)) for r in JOBS if (m := r.search(p.stdout))), None)
    if rate is None or jobs is None:
        sys.exit(f"no jobs/s in the output of {binary}:\n{p.stdout}")
    subprocess.run(["rm", "-rf", data])
    return rate, jobs / wall

binaries = [("new", new)] + ([("baseline", base)] if base else [])
for r in range(1, rounds + 1):
    for who, b in binaries:
        for label, args in modes:
            rate, wall_rate = run(b, label, args)
            runs.setdefault((who, label), []).append((rate, wall_rate))
            print(f"round {r} {who:8} {label:22} {rate:8.0f} jobs/s (end to end {wall_rate:6.0f} jobs/s)", flush=True)

med = {k: (statistics.median(x for x, _ in v), statistics.median(y for _, y in v)) for k, v in runs.items()}
print("\nmedians over the rounds (jobs/s as printed by cafesim run; end to end = jobs / wall time of the command):")
for (who, label), (rate, wall) in med.items():
    print(f"  {who:8} {label:22} {rate:8.0f} jobs/s   end to end {wall:6.0f} jobs/s")
for who, _ in binaries:
    d, p = med[(who, modes[2][0])], med[(who, modes[1][0])]
    print(f"{who}: distributed / in-process ({workers} threads) = {d[0] / p[0]:.2f} (end to end {d[1] / p[1]:.2f})")
if base:
    for label, _ in modes:
        a, b = med[("new", label)], med[("baseline", label)]
        per_round = [x[0] / y[0] for x, y in zip(runs[("new", label)], runs[("baseline", label)])]
        print(f"new / baseline, {label}: {a[0] / b[0]:.2f} (end to end {a[1] / b[1]:.2f}; rounds {min(per_round):.2f}-{max(per_round):.2f})")
PY
