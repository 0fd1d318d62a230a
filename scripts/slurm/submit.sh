#!/usr/bin/env bash
# Runs a pitchroll experiment on a Slurm cluster as N shards, then merges them.
#
#   scripts/slurm/submit.sh [--wait] N OUT_PREFIX EXPERIMENT ARGS...
#
# e.g.  scripts/slurm/submit.sh 64 results/basin-fine basin --omega2 0.46 --res 1000x1000
#
# submits
#   1. a job array of N tasks (scripts/slurm/shards.sbatch), task K running
#        pitchroll EXPERIMENT ARGS... --csv OUT_PREFIX.parts/NAME.csv --shard K/N
#      (NAME is the last component of OUT_PREFIX), and
#   2. a merge job (scripts/slurm/merge.sbatch) that starts once every task has succeeded:
#        pitchroll merge --out OUT_PREFIX OUT_PREFIX.parts
#      which writes OUT_PREFIX.csv, OUT_PREFIX.png and OUT_PREFIX.rrd.
# If a shard fails, the merge job is cancelled instead of waiting forever. With --web among
# ARGS, every shard hosts the web viewer of its own points while it runs and writes its URL
# and the `ssh -L` line that reaches it into its output (see shards.sbatch).
# The jobs' own output goes to OUT_PREFIX.logs/. It prints the two job ids.
#
# --wait   block until the merge job ends, and exit non-zero unless it (and so every
#          shard) succeeded.
#
# Environment:
#   PITCHROLL        the pitchroll binary the jobs run (default: `pitchroll` on PATH);
#                    sbatch hands the environment to the jobs
#   SBATCH_OPTIONS   extra options for both sbatch calls, split at blanks, e.g.
#                    SBATCH_OPTIONS="--partition=short --account=proj42 --cpus-per-task=8"
#
# Paths are made absolute, so the jobs find them whatever their working directory is; the
# jobs run in the current directory, as sbatch does by default.
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
usage="usage: $0 [--wait] N OUT_PREFIX EXPERIMENT ARGS..."

die() {
  echo "submit.sh: $*" >&2
  exit 2
}

wait_flag=()
if [ "${1:-}" = --wait ]; then
  wait_flag=(--wait)
  shift
fi
[ "$#" -ge 3 ] || die "$usage"
n="$1"
out="$2"
shift 2
[[ "$n" =~ ^[1-9][0-9]*$ ]] || die "N must be a positive integer (the number of shards), not '$n'"
if [ -z "$out" ] || [ "${out%/}" != "$out" ]; then
  die "OUT_PREFIX must name a file prefix (not a directory), not '$out'"
fi
for arg in "$@"; do
  case "$arg" in
  --csv | --csv=* | --shard | --shard=*)
    die "do not pass $arg: submit.sh chooses the shards and where they go"
    ;;
  esac
done
command -v sbatch >/dev/null || die "sbatch not found: is this a Slurm login node?"

case "$out" in
/*) ;;
*) out="$PWD/$out" ;;
esac
name="$(basename "$out")"
parts="$out.parts"
logs="$out.logs"
if [ -d "$parts" ] && [ -n "$(ls -A "$parts")" ]; then
  die "$parts already holds files (from an earlier run?); remove it or pick another OUT_PREFIX"
fi
mkdir -p "$parts" "$logs"

extra=()
read -r -a extra <<<"${SBATCH_OPTIONS:-}"

# `sbatch --parsable` prints "ID" or "ID;CLUSTER".
array_id="$(sbatch --parsable --array="0-$((n - 1))" --output="$logs/shard-%A_%a.out" \
  "${extra[@]}" "$here/shards.sbatch" "$@" --csv "$parts/$name.csv")" ||
  die "sbatch refused the job array (its message is above)"
array_id="${array_id%%;*}"
echo "shards: job array $array_id ($n tasks) writing $parts/"
for arg in "$@"; do
  case "$arg" in
  --web | --web=*)
    echo "live: once a shard starts, its web viewer's URL and ssh line: grep -h 'web viewer on' $logs/shard-${array_id}_*.out"
    break
    ;;
  esac
done

# With --wait, sbatch prints the id at once and then blocks until the job ends; reading its
# output through a pipe shows the id straight away (lastpipe keeps merge_id in this shell).
shopt -s lastpipe
merge_id=""
rc=0
sbatch --parsable "${wait_flag[@]}" --dependency="afterok:$array_id" --kill-on-invalid-dep=yes \
  --output="$logs/merge-%j.out" "${extra[@]}" "$here/merge.sbatch" "$out" "$parts" |
  {
    read -r merge_id || true
    merge_id="${merge_id%%;*}"
    if [ -n "$merge_id" ]; then
      echo "merge: job $merge_id (after $array_id) writing $out.csv, $out.png, $out.rrd"
    fi
  } || rc=$?
if [ -z "$merge_id" ]; then
  echo "submit.sh: could not submit the merge job; cancelling job array $array_id" >&2
  scancel "$array_id" || true
  exit 1
fi
[ "${#wait_flag[@]}" -gt 0 ] || exit "$rc"

# sbatch --wait exits with the job's exit code, but with 0 for a job cancelled before it
# started, as the merge is when a shard fails: so ask what became of it. (Should its record
# be gone already, a merge that ran has left its output file; a cancelled one has not.)
state="$(scontrol show job --oneliner "$merge_id" 2>/dev/null |
  sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' || true)"
if [ -z "$state" ] && [ "$rc" -eq 0 ] && [ -e "$logs/merge-$merge_id.out" ]; then
  state=COMPLETED
fi
if [ "$rc" -eq 0 ] && [ "$state" = COMPLETED ]; then
  echo "merge job $merge_id completed: $out.csv, $out.png, $out.rrd"
  exit 0
fi
echo "submit.sh: the merge job $merge_id ended ${state:-in an unknown state} (sbatch exit status $rc);" \
  "see $logs/" >&2
scontrol show job --oneliner "$array_id" 2>/dev/null |
  sed -n 's/.*ArrayJobId=\([0-9]*\) ArrayTaskId=\([^ ]*\) .*JobState=\([^ ]*\) .*ExitCode=\([^ ]*\).*/  shard task \1_\2: \3, exit code \4/p' |
  sort -t_ -k2n >&2 || true
[ "$rc" -ne 0 ] && exit "$rc"
exit 1
