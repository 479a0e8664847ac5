#!/bin/bash
# cafesim on a Slurm allocation: the head on the first node, one worker on every node (the first
# one included) with slots = the node's CPUs. The head exits when the study is over, and the job
# with it. The data directory is on shared storage, so a job that ends early (time limit, scancel,
# a node failure) is continued by submitting this script again.
#
#   CAFESIM_STUDY=$PWD/studies/demo.toml sbatch deploy/slurm/cafesim.sbatch
#
# Settings, from the environment at submission (sbatch passes it on):
#   CAFESIM_STUDY       study file; on a resubmission it may be left out (the head resumes the study
#                       stored in CAFESIM_DATA); without either the head waits for `cafesim submit`
#   CAFESIM_DATA        data directory on shared storage      (default: $SLURM_SUBMIT_DIR/cafesim-data)
#   CAFESIM_TOKEN_FILE  shared token, mode 0600; created if missing (default: ~/.config/cafesim/token)
#   CAFESIM_BIN_DIR     directory with cafesim and cafesim-worker (default: found on PATH)
#   CAFESIM_PORT        the head's port                        (default: 7878)
#   CAFESIM_HEAD_HOST   the name workers use to reach the head (default: the first node's name)
#   CAFESIM_HEAD_ARGS   extra arguments for `cafesim head`, e.g. "--lease-ttl-s 60"
#   CAFESIM_LOG         log filter                             (default: info)
#
# Stopping. Before the time limit Slurm sends SIGTERM to this script only (--signal=B:...). The
# script then drains in order: SIGTERM to the workers, which finish their running jobs, wait until
# the head has acknowledged the results and exit; then SIGTERM to the head, which flushes the store
# and exits. To stop early the same way, signal the script, not the whole job:
#   scancel --batch --signal=TERM JOBID
# (a plain `scancel JOBID` kills everything after Slurm's KillWait; nothing stored is lost, the
# jobs that were running are run again on the next submission).
#
# Written for Slurm 21.08 or newer. Every node must reach the first node on CAFESIM_PORT over the
# cluster's private network; the transport is plaintext (see deploy/README.md, Security).

#SBATCH --job-name=cafesim
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=1
#SBATCH --exclusive
#SBATCH --time=24:00:00
# SIGTERM to the batch shell 10 minutes before the time limit: the longest job plus the head's
# flush must fit in it.
#SBATCH --signal=B:TERM@600
# At most one job of this name per user at a time: two heads must never share a data directory.
# Submit the script twice and the second job waits, then continues where the first stopped.
#SBATCH --dependency=singleton
#SBATCH --output=cafesim-%j.out

set -uo pipefail
: "${SLURM_JOB_ID:?submit this script with sbatch}"

log() { echo "cafesim.sbatch: $(date '+%F %T') $*" >&2; }

bin_dir=${CAFESIM_BIN_DIR:-}
cafesim=${bin_dir:+$bin_dir/}cafesim
worker=${bin_dir:+$bin_dir/}cafesim-worker
data=${CAFESIM_DATA:-$SLURM_SUBMIT_DIR/cafesim-data}
token_file=${CAFESIM_TOKEN_FILE:-$HOME/.config/cafesim/token}
port=${CAFESIM_PORT:-7878}
head_host=${CAFESIM_HEAD_HOST:-$(scontrol show hostnames "$SLURM_JOB_NODELIST" | head -n 1)}
head_url="http://$head_host:$port"
export CAFESIM_LOG=${CAFESIM_LOG:-info}

# The shared token: created once, readable by this user only.
if [[ ! -s $token_file ]]; then
    mkdir -p "$(dirname "$token_file")"
    (umask 077 && head -c 32 /dev/urandom | od -An -tx1 | tr -d ' \n' >"$token_file")
    log "created the token $token_file"
fi
chmod 600 "$token_file"
mkdir -p "$data"

# What the store holds before this job starts (the head is not running yet, so it can be read).
if [[ -e $data/store ]]; then
    "$cafesim" status --data "$data" >&2 || log "cafesim status failed (see above)"
fi

# Signals: the trap only counts them; the waits below look at the count.
signalled=0
trap 'signalled=$((signalled + 1))' TERM INT

# wait_for PID: waits until PID (a child of this shell) has exited, through interruptions by a
# trapped signal, and returns its exit status.
wait_for() {
    local pid=$1 before rc=0 last=0
    while :; do
        before=$signalled
        wait "$pid"
        rc=$?
        if ((signalled == before)); then
            return "$rc"
        fi
        # A signal interrupted the wait. If the child exited meanwhile and its status was
        # already collected, wait now says 127; report the status seen before.
        if ((rc == 127)) && ! kill -0 "$pid" 2>/dev/null; then
            return "$last"
        fi
        last=$rc
    done
}

# The head, on this (the first) node.
head_args=(head --listen "0.0.0.0:$port" --data "$data" --token-file "$token_file")
if [[ -n ${CAFESIM_STUDY:-} ]]; then
    head_args+=(--study "$CAFESIM_STUDY")
fi
# shellcheck disable=SC2206 # split the extra arguments at spaces on purpose
head_args+=(${CAFESIM_HEAD_ARGS:-})
log "head on $head_host:$port, data $data"
"$cafesim" "${head_args[@]}" &
head_pid=$!

# Start the workers once the head accepts connections (opening a large store can take a while).
until (: >"/dev/tcp/$head_host/$port") 2>/dev/null; do
    if ! kill -0 "$head_pid" 2>/dev/null; then
        wait_for "$head_pid"
        head_rc=$?
        log "the head exited with status $head_rc before it listened"
        exit "$head_rc"
    fi
    if ((signalled > 0)); then
        log "signal received before the head listened: stopping it"
        kill -TERM "$head_pid" 2>/dev/null
        wait_for "$head_pid"
        exit $?
    fi
    sleep 1
done

# One worker per node. A step gets every CPU of its nodes by default; --overlap lets it share the
# first node with the head, --cpu-bind=none keeps the task from being pinned to a single CPU.
# SLURM_CPUS_ON_NODE and SLURMD_NODENAME are read inside each task, so they are per node.
log "workers on $SLURM_JOB_NODELIST, head $head_url"
# shellcheck disable=SC2016 # the variables expand in the task, not here
srun --nodes="$SLURM_JOB_NUM_NODES" --ntasks-per-node=1 --overlap --cpu-bind=none \
    --kill-on-bad-exit=0 --job-name=cafesim-worker \
    bash -c 'exec "$0" --head "$1" --token-file "$2" --slots "$SLURM_CPUS_ON_NODE" --name "$SLURMD_NODENAME-$SLURM_JOB_ID"' \
    "$worker" "$head_url" "$token_file" &
srun_pid=$!

# SIGTERM to the worker step's tasks. Not `kill $srun_pid`: srun turns its own SIGTERM into a
# SIGKILL of the tasks, which would not let them drain.
signal_workers() {
    local step
    kill -0 "$srun_pid" 2>/dev/null || return 0
    step=$(squeue --noheader --steps --jobs "$SLURM_JOB_ID" --format '%i %j' 2>/dev/null |
        awk '$2 == "cafesim-worker" { print $1; exit }')
    # The first srun of a batch script is step 0.
    step=${step:-$SLURM_JOB_ID.0}
    log "SIGTERM to the workers (step $step)"
    scancel --signal=TERM "$step"
}

before=$signalled
wait "$head_pid"
head_rc=$?
if ((signalled == before)); then
    # The head exited by itself: the study is over (it has told the workers to drain), or it failed.
    # Nothing can acknowledge results any more: ask the workers that are left to stop, give them a
    # minute, then leave; Slurm ends what remains.
    log "the head exited with status $head_rc"
    signal_workers
    for _ in $(seq 60); do
        kill -0 "$srun_pid" 2>/dev/null || break
        sleep 1
    done
    exit "$head_rc"
fi

# A signal (time limit near, or scancel --batch): drain the workers while the head still runs to
# acknowledge their results, then stop the head.
log "signal received: draining"
signal_workers
wait_for "$srun_pid"
log "workers gone (status $?); SIGTERM to the head"
kill -TERM "$head_pid" 2>/dev/null
wait_for "$head_pid"
head_rc=$?
log "the head exited with status $head_rc"
exit "$head_rc"
