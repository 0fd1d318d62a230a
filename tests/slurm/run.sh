#!/usr/bin/env bash
# The Slurm scripts against a real, throwaway single-node Slurm on this machine.
#
#   PITCHROLL=path/to/pitchroll tests/slurm/run.sh
#
# Starts scripts/slurm/local-cluster.sh (and always stops it again on exit), then for each
# experiment checks that scripts/slurm/submit.sh, sharding it into a job array and merging
# the shards in a dependent job, gives what one process gives: the same CSV tables and PNG,
# byte for byte, and a recording. Then it checks that a failing shard makes
# `submit.sh --wait` fail rather than hang or succeed, that a bad N is refused, and that
# shards started with --web serve their own points live and say where in their output.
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
# Stopped (CI's stage limit, or CI ending without it), it still stops the cluster.
trap 'exit 143' TERM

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

# Live shards: submit.sh with --web; each shard's job output names its web viewer's URL and
# the ssh line that reaches it; the page is served and the shard's stream carries its map as
# it fills in, while it runs; the merge then goes on as for shards nobody watched.
check_live_shards() {
  local dir="$tmp/live" submitter line url page stream pulled puller deadline maps
  mkdir -p "$dir"
  echo "== live shards: submit.sh --wait 2 basin ... --web"
  (cd "$dir" && timeout "$job_timeout" "$slurm/submit.sh" --wait 2 "$dir/live" \
    basin --res 40x40 --omega2 0.46 --t-end 8000 --web) >"$dir/submit.out" 2>&1 &
  submitter=$!
  deadline=$((SECONDS + job_timeout))
  line=""
  until [ -n "$line" ]; do
    line="$(grep -h 'web viewer on' "$dir"/live.logs/shard-*.out 2>/dev/null | head -n 1 || true)"
    kill -0 "$submitter" 2>/dev/null || [ -n "$line" ] ||
      fail "$dir" "the live shards ended without naming a web viewer: $(cat "$dir/submit.out")"
    [ "$SECONDS" -lt "$deadline" ] || fail "$dir" "no shard named its web viewer in ${job_timeout} s"
    sleep 0.2
  done
  url="$(sed -n 's/.*web viewer on \(http:[^ ]*\) .*/\1/p' <<<"$line")"
  page="$(sed -n 's|^http://127\.0\.0\.1:\([0-9]*\)/.*|\1|p' <<<"$url")"
  stream="$(sed -n 's|.*127\.0\.0\.1:\([0-9]*\)/proxy$|\1|p' <<<"$url")"
  [ -n "$page" ] && [ -n "$stream" ] || fail "$dir" "no URL on 127.0.0.1 in: $line"
  grep -qF "ssh -N -L $page:127.0.0.1:$page -L $stream:127.0.0.1:$stream " <<<"$line" ||
    fail "$dir" "the job output has no ssh -L line for ports $page and $stream: $line"
  # The page read whole first: `grep -q` stops reading at its match, and the writer of a pipe
  # into it can then fail on a broken pipe (under pipefail, a failure of the check).
  local served
  served="$(python3 -c 'import sys, urllib.request; print(urllib.request.urlopen(sys.argv[1], timeout=10).read().decode())' "$url")" ||
    fail "$dir" "$url could not be read"
  grep -qi '<html' <<<"$served" || fail "$dir" "$url serves no page"
  pulled="$dir/pulled.rrd"
  "${RERUN_CLI:-rerun}" "rerun+http://127.0.0.1:$stream/proxy" --bind 127.0.0.1 \
    --port "$((20000 + RANDOM % 20000))" --save "$pulled" >"$dir/puller.log" 2>&1 &
  puller=$!
  wait "$submitter" || fail "$dir" "submit.sh --wait failed for the live shards: $(cat "$dir/submit.out")"
  # The shard's end closed the stream: the viewer saves what it got and stops.
  timeout 30 tail --pid="$puller" -f /dev/null || kill "$puller" 2>/dev/null || true
  "${RERUN_CLI:-rerun}" rrd verify "$pulled" >/dev/null 2>&1 ||
    fail "$dir" "the stream pulled from the live shard does not verify: $(tail -n 5 "$dir/puller.log")"
  maps="$("${RERUN_CLI:-rerun}" rrd print "$pulled" 2>/dev/null | grep -c ' - /basin/map - ' || true)"
  [ "$maps" -ge 2 ] || fail "$dir" "the live shard streamed $maps maps, not the map as it filled in"
  [ -s "$dir/live.csv" ] || fail "$dir" "the merge after the live shards wrote no $dir/live.csv"
  echo "   $url served its page; the stream carried $maps maps; the merge wrote $(wc -l <"$dir/live.csv") lines"
}

# Requeued shards resume: a basin in 2 shards, task 0 requeued by `scontrol requeue` (as a
# preemption does) and task 1 warned of its time limit by `scancel --signal=USR1 --batch`
# (it requeues itself), each once its checkpoint holds units; both resume from their own
# checkpoints and the merge gives the single process's tables and figure.
check_requeue() {
  local dir="$tmp/requeue" submitter deadline array k log
  local args=(basin --res 60x60 --t-end 3000)
  mkdir -p "$dir"
  echo "== requeue: submit.sh --wait 2 ${args[*]}; scontrol requeue of shard 0, scancel --signal=USR1 of shard 1"
  "$PITCHROLL" "${args[@]}" --csv "$dir/single.csv" --png "$dir/single.png" --rrd "$dir/single.rrd" \
    >/dev/null 2>&1 || fail "$dir" "requeue: the single-process run failed"
  (cd "$dir" && timeout "$job_timeout" "$slurm/submit.sh" --wait 2 "$dir/rq" "${args[@]}") \
    >"$dir/submit.out" 2>&1 &
  submitter=$!
  deadline=$((SECONDS + job_timeout))
  array=""
  until [ -n "$array" ]; do
    array="$(sed -n 's/^shards: job array \([0-9]*\) .*/\1/p' "$dir/submit.out")"
    [ "$SECONDS" -lt "$deadline" ] || fail "$dir" "requeue: no job array submitted: $(cat "$dir/submit.out")"
    sleep 0.1
  done
  for k in 0 1; do
    # A checkpoint holds units once it is longer than its header record (8-byte length,
    # 4-byte checksum, the header) and the next record's framing.
    until python3 - "$dir/rq.parts/rq.shard-$k-of-2.checkpoint" <<'PY'
import os, struct, sys
try:
    data = open(sys.argv[1], "rb").read()
except OSError:
    sys.exit(1)
sys.exit(0 if len(data) >= 12 and len(data) > 24 + struct.unpack("<Q", data[:8])[0] else 1)
PY
    do
      kill -0 "$submitter" 2>/dev/null || fail "$dir" "requeue: the job ended before shard $k held units: $(cat "$dir/submit.out")"
      [ "$SECONDS" -lt "$deadline" ] || fail "$dir" "requeue: shard $k kept no units in ${job_timeout} s"
      sleep 0.1
    done
  done
  scontrol requeue "${array}_0" || fail "$dir" "requeue: scontrol requeue ${array}_0 was refused"
  scancel --signal=USR1 --batch "${array}_1" || fail "$dir" "requeue: scancel --signal=USR1 ${array}_1 was refused"
  wait "$submitter" || fail "$dir" "requeue: submit.sh --wait failed: $(cat "$dir/submit.out")"
  for k in 0 1; do
    log="$(ls "$dir"/rq.logs/shard-"${array}"_"$k".out)"
    grep -q "requeued 1 times" "$log" || fail "$dir" "requeue: shard $k was not run again after its requeue"
    grep -q "resuming: " "$log" || fail "$dir" "requeue: shard $k did not resume from its checkpoint"
    [ ! -e "$dir/rq.parts/rq.shard-$k-of-2.checkpoint" ] || fail "$dir" "requeue: shard $k left its checkpoint"
  done
  grep -q "warned of its end: requeued" "$dir"/rq.logs/shard-"${array}"_1.out ||
    fail "$dir" "requeue: shard 1 did not requeue itself when warned"
  for table in .csv .attractors.csv .png; do
    cmp "$dir/single$table" "$dir/rq$table" || fail "$dir" "requeue: the merged $table differs from the single run's"
  done
  echo "   both shards requeued and resumed; the merge is the single process's tables and figure"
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
check_requeue
check_live_shards
check_failure_is_reported
echo "slurm test: passed"
