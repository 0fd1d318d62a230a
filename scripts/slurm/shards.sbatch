#!/usr/bin/env bash
# One shard of a pitchroll experiment, as one task of a Slurm job array.
#
#   sbatch --array=0-$((N - 1)) scripts/slurm/shards.sbatch EXPERIMENT ARGS... --csv DIR/NAME.csv
#
# Task K of the N runs `pitchroll EXPERIMENT ARGS... --shard K/N`, which writes
# DIR/NAME.shard-K-of-N.csv, .rrd and .part; `pitchroll merge` (scripts/slurm/merge.sbatch)
# joins them afterwards. EXPERIMENT is one of sweep, basin, bifurcation, atlas, integrity.
# scripts/slurm/submit.sh does all of this, merge included, in one command.
#
# The array must be 0-(N-1), every index once (a limit such as --array=0-99%10 is fine).
# To rerun only some shards of an N-shard run, say which N they belong to:
#   PITCHROLL_SHARD_COUNT=N sbatch --array=3,7 scripts/slurm/shards.sbatch ...
#
# The binary is $PITCHROLL if set, else `pitchroll` on PATH. sbatch passes the submitting
# shell's environment on to the job, so set PITCHROLL (or PATH) before submitting.
#
# Live shards: with --web among ARGS, each shard hosts Rerun's web viewer showing its own
# points as they finish, on ports of its node's loopback chosen free (unless --web-port and
# --serve-port say which), and writes the page's URL and the `ssh -L` command that reaches it
# (through the login node the job was submitted from) into the job's output:
#   grep -h 'web viewer on' OUT_PREFIX.logs/shard-*.out
# The servers stop when the shard's part is written, so that the merge can start.
#
# Preemption, node failure, the time limit: a task that is stopped resumes. pitchroll keeps
# every finished unit of its shard in NAME.shard-K-of-N.checkpoint (synced every second), and
# every task runs with --resume, so a requeued task continues from its own checkpoint (a first
# run finds none and starts afresh). The task is requeueable (--requeue): Slurm requeues it
# after a preemption or a node failure, or when asked (`scontrol requeue JOB_K`), sending
# SIGTERM first, on which pitchroll stops and keeps its checkpoint. Before the time limit
# Slurm warns the script with SIGUSR1 (--signal=B:USR1@120, two minutes ahead): the script
# then stops pitchroll the same way and requeues its own task, which continues where it
# stopped; `scancel --signal=USR1 --batch JOB_K` gives the same warning by hand. A requeued
# task's output is appended to its log (--open-mode=append), so the log tells the whole story.
#
# The #SBATCH lines below are defaults; options given to sbatch override them. There is no
# CPU count here: ask for what your cluster and the experiment merit, e.g.
# --cpus-per-task=8, and pitchroll's thread pool (RAYON_NUM_THREADS) follows it.
#SBATCH --job-name=pitchroll-shard
#SBATCH --output=slurm-%A_%a.out
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --signal=B:USR1@120
set -euo pipefail

if [ -z "${SLURM_ARRAY_TASK_ID:-}" ] || [ -z "${SLURM_ARRAY_TASK_COUNT:-}" ]; then
  echo "shards.sbatch: not a job-array task; submit with sbatch --array=0-(N-1)" >&2
  exit 2
fi
if [ "$#" -lt 1 ]; then
  echo "shards.sbatch: usage: sbatch --array=0-(N-1) shards.sbatch EXPERIMENT ARGS..." >&2
  exit 2
fi

# has_flag FLAG ARGS...: whether ARGS hold FLAG (as `FLAG` or `FLAG=VALUE`).
has_flag() {
  local flag="$1" arg
  shift
  for arg in "$@"; do
    case "$arg" in
    "$flag" | "$flag"=*) return 0 ;;
    esac
  done
  return 1
}

shard="$SLURM_ARRAY_TASK_ID"
if [ -n "${PITCHROLL_SHARD_COUNT:-}" ]; then
  count="$PITCHROLL_SHARD_COUNT"
else
  count="$SLURM_ARRAY_TASK_COUNT"
  # With --array=1-3 or 0-8:2 the task ids would not be the shards 0..N-1 of N.
  if [ "${SLURM_ARRAY_TASK_MIN:-0}" != 0 ] || [ "${SLURM_ARRAY_TASK_MAX:-}" != $((count - 1)) ]; then
    echo "shards.sbatch: the array is ${SLURM_ARRAY_TASK_MIN:-?}-${SLURM_ARRAY_TASK_MAX:-?}" \
      "with $count tasks; it must be 0-$((count - 1)) (or set PITCHROLL_SHARD_COUNT)" >&2
    exit 2
  fi
fi
if ! [[ "$count" =~ ^[1-9][0-9]*$ ]] || [ "$shard" -ge "$count" ]; then
  echo "shards.sbatch: shard $shard of '$count' is out of range" >&2
  exit 2
fi

# Only when the job asked for CPUs: otherwise pitchroll picks its own thread count.
if [ -n "${SLURM_CPUS_PER_TASK:-}" ]; then
  export RAYON_NUM_THREADS="$SLURM_CPUS_PER_TASK"
fi

# Shards sharing a node must not compete for one port: unless told, each takes free ones.
live=()
if has_flag --web "$@"; then
  has_flag --web-port "$@" || live+=(--web-port 0)
  has_flag --serve-port "$@" || live+=(--serve-port 0)
fi

task="${SLURM_ARRAY_JOB_ID:-?}_$shard"
echo "shards.sbatch: job $task on $(hostname): shard $shard/$count" \
  "(run ${SLURM_RESTART_COUNT:-0} of it: requeued ${SLURM_RESTART_COUNT:-0} times)" >&2
"${PITCHROLL:-pitchroll}" "$@" "${live[@]}" --shard "$shard/$count" --resume &
child=$!
requeue_asked=""
# SIGTERM (Slurm stopping or requeueing the task): pitchroll stops and keeps its checkpoint.
trap 'kill -TERM "$child" 2>/dev/null || true' TERM
# SIGUSR1 (the time limit is near): the same, then the task requeues itself.
trap 'requeue_asked=1; kill -TERM "$child" 2>/dev/null || true' USR1
status=0
# `wait` returns early when a trapped signal arrives: wait again until pitchroll has ended.
while :; do
  wait "$child" && status=0 || status=$?
  kill -0 "$child" 2>/dev/null || break
done
if [ -n "$requeue_asked" ]; then
  echo "shards.sbatch: job $task warned of its end: requeued to resume from its checkpoint" >&2
  scontrol requeue "$task"
  exit 0
fi
exit "$status"
