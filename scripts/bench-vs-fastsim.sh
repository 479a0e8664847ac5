#!/usr/bin/env bash
# Speed comparison: cafesim (criterion bench `udds_midsize_0p1s`) against NREL FASTSim 3.1.0,
# both measured in one run on the same machine. See scripts/README.md.
#
# Usage:  scripts/bench-vs-fastsim.sh            (from anywhere; paths are relative to the repo root)
#
# Environment overrides:
#   CAFESIM_CRITERION_JSON  use this criterion estimates.json instead of running `cargo bench`
#                           (the Rust bench is then NOT run; meant for testing the parsing)
#   FASTSIM_RUNS            timed FASTSim runs (default 30)
#   BENCH_ROUNDS            rounds of (cargo bench, FASTSim), reported as medians (default 3)
#   FASTSIM_VENV            virtualenv for FASTSim (default $REPO/.venv-fastsim)
#   FASTSIM_BASELINE        timing script (default $REPO/../shared/tools/fastsim_baseline.py)
#   PYTHON                  interpreter used to create the venv and read JSON (default python3)
#   BENCH_CASE              conventional (default: bench udds_midsize_0p1s against FASTSim's
#                           2012_Ford_Fusion.yaml), hybrid (udds_par_hev_0p1s, the midsize
#                           parallel HEV, against FASTSim's 2016_TOYOTA_Prius_Two.yaml) or mild
#                           (udds_bisg_0p1s, the midsize BISG mild hybrid, against the same Prius)
#                           or bev (udds_bev300_0p1s, the midsize BEV300, against FASTSim's
#                           2020 Chevrolet Bolt EV thrml.yaml)
set -euo pipefail

FASTSIM_VERSION="3.1.0"
BENCH_CASE="${BENCH_CASE:-conventional}"
case "$BENCH_CASE" in
    conventional) BENCH_ID="udds_midsize_0p1s"; CASE_LABEL="midsize conventional" ;;
    hybrid) BENCH_ID="udds_par_hev_0p1s"; CASE_LABEL="midsize parallel HEV vs FASTSim's Prius" ;;
    mild) BENCH_ID="udds_bisg_0p1s"; CASE_LABEL="midsize BISG mild hybrid vs FASTSim's Prius" ;;
    bev) BENCH_ID="udds_bev300_0p1s"; CASE_LABEL="midsize BEV300 vs FASTSim's Bolt" ;;
    *) echo "bench-vs-fastsim: error: BENCH_CASE must be conventional, hybrid, mild or bev, got '$BENCH_CASE'" >&2; exit 2 ;;
esac
# FASTSim's side: the Prius for both hybrid cases.
FASTSIM_KIND="$BENCH_CASE"
[[ "$BENCH_CASE" == mild ]] && FASTSIM_KIND=hybrid
export BENCH_CASE CASE_LABEL FASTSIM_KIND

die() { echo "bench-vs-fastsim: error: $*" >&2; exit 1; }
log() { echo "bench-vs-fastsim: $*" >&2; }

SCRIPT_DIR="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
REPO="$(cd "$SCRIPT_DIR/.." && pwd)"
cd "$REPO"

PYTHON="${PYTHON:-python3}"
FASTSIM_RUNS="${FASTSIM_RUNS:-30}"
ROUNDS="${BENCH_ROUNDS:-3}"
FASTSIM_VENV="${FASTSIM_VENV:-$REPO/.venv-fastsim}"
FASTSIM_BASELINE="${FASTSIM_BASELINE:-$REPO/../shared/tools/fastsim_baseline.py}"
TARGET_DIR="${CARGO_TARGET_DIR:-$REPO/target}"

command -v "$PYTHON" >/dev/null 2>&1 || die "$PYTHON not found (needed to create the FASTSim venv and read JSON)"
[[ "$FASTSIM_RUNS" =~ ^[1-9][0-9]*$ ]] || die "FASTSIM_RUNS must be a positive integer, got '$FASTSIM_RUNS'"
[[ "$ROUNDS" =~ ^[1-9][0-9]*$ ]] || die "BENCH_ROUNDS must be a positive integer, got '$ROUNDS'"
if [[ -f "$FASTSIM_BASELINE" ]]; then FASTSIM_BASELINE="$(cd "$(dirname "$FASTSIM_BASELINE")" && pwd)/$(basename "$FASTSIM_BASELINE")"; fi
[[ -f "$FASTSIM_BASELINE" ]] || die "FASTSim timing script not found at $FASTSIM_BASELINE
  (expected the shared tool at <repo>/../shared/tools/fastsim_baseline.py; set FASTSIM_BASELINE to override)"

# Warn when compilers are running (e.g. a parallel cargo build): on a small machine they roughly
# double FASTSim's median and skew criterion the same way.
warn_if_busy() {
    local n
    n="$(pgrep -c -x rustc 2>/dev/null || true)"
    if [[ "${n:-0}" -gt 0 ]]; then
        log "WARNING: $n rustc process(es) running while measuring ($1); timings will be inflated, re-run on a quiet machine"
    fi
}

TMPDIR_RUN="$(mktemp -d)"
trap 'rm -rf "$TMPDIR_RUN"' EXIT

# ---------------------------------------------------------------- machine
echo "== machine"
echo "date:      $(date -u '+%Y-%m-%dT%H:%M:%SZ')"
echo "nproc:     $(nproc)"
cpu_model="$(grep -m1 '^model name' /proc/cpuinfo 2>/dev/null | cut -d: -f2- | sed 's/^ *//')"
echo "cpu:       ${cpu_model:-unknown}"
echo "loadavg:   $(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null || echo unknown)  (other busy processes skew both timings)"
git_rev="$(git -C "$REPO" rev-parse --short HEAD 2>/dev/null || echo 'no commit')"
if [[ -n "$(git -C "$REPO" status --porcelain 2>/dev/null || true)" ]]; then git_rev="$git_rev (dirty tree)"; fi
echo "git:       $git_rev"

# ---------------------------------------------------------------- (a) FASTSim venv
venv_py="$FASTSIM_VENV/bin/python"
have_fastsim() {
    [[ -x "$venv_py" ]] && "$venv_py" - "$FASTSIM_VERSION" <<'EOF' >/dev/null 2>&1
import sys
import fastsim
sys.exit(0 if fastsim.__version__ == sys.argv[1] else 1)
EOF
}
if ! have_fastsim; then
    if [[ ! -x "$venv_py" ]]; then
        log "creating virtualenv $FASTSIM_VENV"
        "$PYTHON" -m venv "$FASTSIM_VENV" || die "could not create virtualenv $FASTSIM_VENV"
    fi
    log "installing fastsim==$FASTSIM_VERSION into $FASTSIM_VENV (needs PyPI)"
    "$venv_py" -m pip install "fastsim==$FASTSIM_VERSION" >&2 \
        || die "pip install fastsim==$FASTSIM_VERSION failed (see pip's error above)"
    have_fastsim || die "fastsim $FASTSIM_VERSION still not importable from $venv_py after install"
fi

# ---------------------------------------------------------------- (b, c) rounds
# Each round runs the criterion bench and then FASTSim. On a shared VM the host's load changes from
# one minute to the next and may slow one side of a round only; the report gives the median over
# the rounds of each side and of the rounds' ratios.
if [[ -n "${CAFESIM_CRITERION_JSON:-}" ]]; then
    [[ "$ROUNDS" == 1 ]] || log "CAFESIM_CRITERION_JSON set: one round only"
    ROUNDS=1
fi

# Runs the criterion bench (or takes CAFESIM_CRITERION_JSON) and prints the path of its estimates.
cafesim_round() {
    local crit_json stamp
    if [[ -n "${CAFESIM_CRITERION_JSON:-}" ]]; then
        crit_json="$CAFESIM_CRITERION_JSON"
        log "CAFESIM_CRITERION_JSON set: NOT running cargo bench, reading $crit_json"
        [[ -f "$crit_json" ]] || die "CAFESIM_CRITERION_JSON points to a missing file: $crit_json"
        echo "$crit_json"
        return
    fi
    command -v cargo >/dev/null 2>&1 || die "cargo not found"
    stamp="$TMPDIR_RUN/bench-start"
    touch "$stamp"
    warn_if_busy "before cargo bench"
    echo >&2
    echo "== cafesim: cargo bench -p simcore --bench udds -- --noplot" >&2
    cargo bench -p simcore --bench udds -- --noplot >&2 || die "cargo bench -p simcore --bench udds failed"
    crit_json="$TARGET_DIR/criterion/$BENCH_ID/new/estimates.json"
    if [[ ! -f "$crit_json" ]]; then
        # Bench registered as a function inside a group: target/criterion/<group>/udds_midsize_0p1s/new/
        mapfile -t found < <(find "$TARGET_DIR/criterion" -path "*/$BENCH_ID/new/estimates.json" 2>/dev/null)
        if [[ ${#found[@]} -eq 1 ]]; then
            crit_json="${found[0]}"
            log "using $crit_json (bench id is inside a criterion group)"
        elif [[ ${#found[@]} -gt 1 ]]; then
            die "several criterion results match $BENCH_ID: ${found[*]}; set CAFESIM_CRITERION_JSON to the one to use"
        else
            die "criterion estimates not found at $TARGET_DIR/criterion/$BENCH_ID/new/estimates.json
  (is the bench in simcore/benches/udds.rs named '$BENCH_ID'?)"
        fi
    fi
    [[ "$crit_json" -nt "$stamp" ]] || die "$crit_json was not rewritten by this cargo bench run (stale result from an earlier run?)"
    echo "$crit_json"
}

crit_files=()
fs_files=()
for ((round = 1; round <= ROUNDS; round++)); do
    echo
    echo "== round $round of $ROUNDS"
    crit_json="$(cafesim_round)" || exit 1
    cp "$crit_json" "$TMPDIR_RUN/criterion-$round.json"
    crit_files+=("$TMPDIR_RUN/criterion-$round.json")

    warn_if_busy "FASTSim"
    echo
    echo "== FASTSim: $venv_py $FASTSIM_BASELINE --kind $FASTSIM_KIND --runs $FASTSIM_RUNS --json"
    fs_json="$TMPDIR_RUN/fastsim-$round.json"
    "$venv_py" "$FASTSIM_BASELINE" --kind "$FASTSIM_KIND" --runs "$FASTSIM_RUNS" --json >"$fs_json" \
        || die "FASTSim baseline failed"
    fs_files+=("$fs_json")
done

# ---------------------------------------------------------------- (d) report
echo
"$PYTHON" - "$FASTSIM_VERSION" "$FASTSIM_RUNS" "$ROUNDS" "${crit_files[@]}" "${fs_files[@]}" <<'EOF'
import json, math, os, statistics, sys
kind, label = os.environ["FASTSIM_KIND"], os.environ["CASE_LABEL"]
want_version, runs, rounds = sys.argv[1], sys.argv[2], int(sys.argv[3])
crit_paths, fs_paths = sys.argv[4:4 + rounds], sys.argv[4 + rounds:4 + 2 * rounds]

def cafesim_ms(path):
    try:
        with open(path) as f:
            v = json.load(f)["median"]["point_estimate"]
    except (OSError, ValueError, KeyError, TypeError) as e:
        sys.exit(f"bench-vs-fastsim: error: cannot read .median.point_estimate from {path}: {e!r}")
    if not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
        sys.exit(f"bench-vs-fastsim: error: bad .median.point_estimate in {path}: {v!r}")
    return float(v) / 1e6

def fastsim_row(path):
    with open(path) as f:
        fs = json.load(f)
    if fs.get("fastsim_version") != want_version:
        sys.exit(f"bench-vs-fastsim: error: baseline ran fastsim {fs.get('fastsim_version')!r}, expected {want_version}")
    rows = [r for r in fs.get("results", []) if r.get("kind") == kind and r.get("cycle") == "udds.csv"]
    if len(rows) != 1:
        sys.exit(f"bench-vs-fastsim: error: expected one {kind}/udds.csv row in the FASTSim output, got {len(rows)}")
    return fs, rows[0]

def fmt(ms: float) -> str:
    if ms >= 100: return f"{ms:.0f}"
    if ms >= 10: return f"{ms:.1f}"
    if ms >= 1: return f"{ms:.2f}"
    return f"{ms:.3g}"

xs, ys, ratios = [], [], []
print(f"== result (UDDS, {label}; per-cycle medians)")
for i, (cp, fp) in enumerate(zip(crit_paths, fs_paths), 1):
    fs, r = fastsim_row(fp)
    x, y = cafesim_ms(cp), float(r["median_ms"])
    xs.append(x); ys.append(y); ratios.append(y / x)
    print(f"round {i}: cafesim {fmt(x)} ms (criterion, 0.1 s step) | FASTSim {fmt(y)} ms "
          f"(min {fmt(r['min_ms'])} ms, {r['steps']} steps at 1 s, {r['per_step_us']:.2f} us/step) "
          f"| ratio {y / x:.3g}")
x, y = statistics.median(xs), statistics.median(ys)
ratio = y / x
print(f"cafesim  median: {fmt(x)} ms  (median of {rounds} round(s); fastest {fmt(min(xs))} ms, "
      f"slowest {fmt(max(xs))} ms)")
print(f"FASTSim  median: {fmt(y)} ms  (median of {rounds} round(s); fastsim {fs['fastsim_version']}, "
      f"{r['vehicle']}, {runs} runs each)")
print(f"ratio FASTSim/cafesim: {ratio:.3g}  (of the two medians; the rounds' own ratios have median "
      f"{statistics.median(ratios):.3g}, range {min(ratios):.3g}-{max(ratios):.3g})")
print()
print("README row:")
print(f"| UDDS, {label} | cafesim 0.1 s step: {fmt(x)} ms "
      f"| FASTSim {fs['fastsim_version']} 1 s step: {fmt(y)} ms | ratio {ratio:.3g} |")
EOF
