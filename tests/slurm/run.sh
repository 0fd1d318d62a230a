#!/usr/bin/env bash
# The Slurm scripts against a real, throwaway single-node Slurm on this machine.
#
#   PITCHROLL=path/to/pitchroll tests/slurm/run.sh
#
# Starts scripts/slurm/local-cluster.sh (and always stops it again on exit), then for each
# experiment checks that scripts/slurm/submit.sh, sharding it into a job array and merging
# the shards in a dependent job, gives what one process gives: the same CSV tables and PNG,
# byte for byte, and a recording. Then it checks that a failing shard makes
# `submit.sh --wait` fail rather than hang or succeed, and that a bad N is refused.
#
# PITCHROLL defaults to the release build in $CARGO_TARGET_DIR (or ~/.cache/pitchroll-target).
# Needs root and the packages slurm-wlm and munge, and the ports 16817 and 16818 free. The
# cluster's state goes into the test's temporary directory (kept on failure) unless
# PITCHROLL_SLURM_DIR says otherwise; either way the cluster is stopped at the end.
# PITCHROLL_SLURM_SHARDS (3) sets the number of shards per experiment.
set -euo pipefail

repo="$(cd "$(dirname "$0")/../.." && pwd)"
slurm="$repo/scripts/slurm"
shards="${PITCHROLL_SLURM_SHARDS:-3}"
job_timeout="${PITCHROLL_SLURM_TIMEOUT:-600}" # seconds for one submit.sh --wait

PITCHROLL="${PITCHROLL:-${CARGO_TARGET_DIR:-$HOME/.cache/pitchroll-target}/release/pitchroll}"
PITCHROLL="$(realpath "$PITCHROLL" 2>/dev/null || echo "$PITCHROLL")"
export PITCHROLL # the jobs run it: sbatch hands them this environment
if [ ! -x "$PITCHROLL" ]; then
  echo "slurm test: no pitchroll binary at $PITCHROLL (build it, or set PITCHROLL)" >&2
  exit 1
fi

tmp="$(mktemp -d "${TMPDIR:-/tmp}/pitchroll-slurm-test.XXXXXX")"
chmod 0755 "$tmp" # munged wants its socket's directories searchable by all
export PITCHROLL_SLURM_DIR="${PITCHROLL_SLURM_DIR:-$tmp/cluster}"
export SLURM_CONF="$PITCHROLL_SLURM_DIR/slurm.conf"

finish() {
  local rc=$?
  "$slurm/local-cluster.sh" stop || rc=1
  if [ "$rc" -eq 0 ]; then
    rm -rf "$tmp"
  else
    echo "slurm test: FAILED; files kept in $tmp" >&2
  fi
  exit "$rc"
}
trap finish EXIT

# Prints the jobs' output files under $1 and the daemons' logs, then fails.
fail() {
  local dir="$1" file
  shift
  echo "slurm test: FAILED: $*" >&2
  for file in "$dir"/*.logs/*.out; do
    [ -f "$file" ] || continue
    echo "----- $file -----" >&2
    cat "$file" >&2
  done
  for file in "$PITCHROLL_SLURM_DIR"/log/slurmctld.log "$PITCHROLL_SLURM_DIR"/log/slurmd.log; do
    [ -f "$file" ] || continue
    echo "----- last lines of $file -----" >&2
    tail -n 30 "$file" >&2
  done
  exit 1
}

# check_experiment NAME ARGS...: `pitchroll ARGS...` in one process, and sharded over the
# cluster in $shards jobs, must give the same rows, and both a PNG and a recording.
check_experiment() {
  local name="$1" dir started ext count single table
  shift
  dir="$tmp/$name"
  mkdir -p "$dir"
  echo "== $name: pitchroll $*"
  "$PITCHROLL" "$@" --csv "$dir/single.csv" --png "$dir/single.png" --rrd "$dir/single.rrd" ||
    fail "$dir" "$name: the single-process run failed"
  started=$SECONDS
  # Run from the directory of the outputs: the jobs inherit it as their working directory.
  (cd "$dir" && timeout "$job_timeout" "$slurm/submit.sh" --wait "$shards" "$dir/$name" "$@") ||
    fail "$dir" "$name: submit.sh --wait $shards failed"
  echo "   $shards shards and the merge took $((SECONDS - started)) s on the cluster"

  count="$(find "$dir/$name.parts" -name "$name.shard-*-of-$shards.part" | wc -l)"
  [ "$count" -eq "$shards" ] ||
    fail "$dir" "$name: $count shard .part files in $dir/$name.parts, not $shards"
  # Every table the single run wrote (NAME.csv, and companions such as the basin's
  # NAME.attractors.csv) must be the same merged, byte for byte (rows in the same order too),
  # and so must the figure.
  for single in "$dir"/single.csv "$dir"/single.*.csv; do
    [ -f "$single" ] || continue
    table="${single#"$dir/single"}" # .csv, .attractors.csv
    [ -f "$dir/$name$table" ] || fail "$dir" "$name: the merge wrote no $dir/$name$table"
    if ! cmp "$single" "$dir/$name$table"; then
      diff "$single" "$dir/$name$table" | head -n 20 >&2 || true
      fail "$dir" "$name: $dir/$name$table differs from the single run's"
    fi
  done
  cmp "$dir/single.png" "$dir/$name.png" ||
    fail "$dir" "$name: the merged figure differs from the single run's"
  [ -s "$dir/$name.rrd" ] || fail "$dir" "$name: the merge wrote no $dir/$name.rrd"
  echo "   the same tables ($(wc -l <"$dir/$name.csv") lines) and figure as one process; rrd written"
}

# A shard that fails must cancel the merge, and submit.sh --wait must say so, not hang.
check_failure_is_reported() {
  local dir="$tmp/failing"
  mkdir -p "$dir"
  echo "== a failing shard (PITCHROLL=false)"
  if (cd "$dir" && PITCHROLL=false timeout "$job_timeout" "$slurm/submit.sh" --wait 2 "$dir/failing" sweep) \
    2>"$dir/submit.err"; then
    fail "$dir" "submit.sh --wait succeeded although every shard failed"
  fi
  grep -q CANCELLED "$dir/submit.err" ||
    fail "$dir" "submit.sh --wait did not report the merge as cancelled: $(cat "$dir/submit.err")"
  echo "   refused: $(head -n 1 "$dir/submit.err")"
}

check_bad_counts_are_refused() {
  local n
  for n in 0 -1 x 1.5 ''; do
    if "$slurm/submit.sh" "$n" "$tmp/never" sweep 2>/dev/null; then
      fail "$tmp" "submit.sh accepted N='$n'"
    fi
  done
  [ ! -e "$tmp/never.parts" ] || fail "$tmp" "submit.sh made a parts folder for a bad N"
}

started=$SECONDS
eval "$("$slurm/local-cluster.sh" start)"
echo "cluster up in $((SECONDS - started)) s ($(sinfo --version))"

check_bad_counts_are_refused
# The experiments and their sizes: small, so that each takes seconds.
check_experiment sweep sweep --param omega2 --from 0.44 --to 0.52 --points 5 --t-end 600
check_experiment basin basin --res 6x6 --omega2 0.46 --t-end 300
check_experiment atlas atlas --x omega2:0.44:0.52:3 --y f1:0.002:0.008:2 --t-end 300
check_experiment bifurcation bifurcation --param f1 --from 0 --to 0.02 --points 7 --t-end 300
check_experiment integrity integrity --omega2 0.46 --param f1 --from 0.004 --to 0.03 --points 3 --res 5x5 --t-end 300
check_failure_is_reported
echo "slurm test: passed"
