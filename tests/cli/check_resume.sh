#!/usr/bin/env bash
# A run stopped part-way and resumed from its checkpoint writes the same trajectory, bit for bit, as
# the uninterrupted run, on every host backend of the build, and the same summary of the whole run (its
# initial energy, maxima and energy balance, the whole run's and each member's: an ensemble of two, so
# that the checkpoint carries one ledger per member; all but the timings); a second fresh run into the
# same output is refused while the interrupted one waits for --resume.
set -eu
dustagg=$1; work=$2; scene=$3
rm -rf "$work"; mkdir -p "$work"; cd "$work"
fail() { echo "FAIL: $*"; exit 1; }
same_frames() {  # same_frames DIR_A DIR_B FRAMES
  for f in $(seq 0 $(($3 - 1))); do
    "$dustagg" export "$1/trajectory.h5" --frame "$f" --format csv --output a.csv --overwrite
    "$dustagg" export "$2/trajectory.h5" --frame "$f" --format csv --output b.csv --overwrite
    cmp -s <(tail -n +2 a.csv) <(tail -n +2 b.csv) || return 1
  done
}
backends="reference $("$dustagg" info --json | grep -o '"kokkos-[a-z]*"' | tr -d '"' | grep -v cuda | grep -v hip || true)"
for backend in $backends; do
  args=(run "$scene" --set run.steps=60 --set run.output_every=10 --set ensemble.members=2 --backend "$backend")
  "$dustagg" "${args[@]}" --output "whole-$backend" > /dev/null 2>&1
  set +e
  "$dustagg" "${args[@]}" --output "cut-$backend" --checkpoint-every 20 --stop-after 47 > /dev/null 2> err
  status=$?
  set -e
  [ "$status" -eq 3 ] || fail "$backend: the interrupted run exited with $status"
  [ -s ".cut-$backend.partial/checkpoint.h5" ] || fail "$backend: no checkpoint left by the interrupted run"
  [ -e "cut-$backend" ] && fail "$backend: an interrupted run left a complete-looking output"
  if "$dustagg" "${args[@]}" --output "cut-$backend" > /dev/null 2> err; then fail "$backend: a fresh run replaced an interrupted one"; fi
  grep -q -- "--resume" err || fail "$backend: the refusal does not point to --resume"
  "$dustagg" run --resume "cut-$backend" > /dev/null 2>&1 || fail "$backend: resume failed"
  [ -e ".cut-$backend.partial" ] && fail "$backend: the partial directory remains after the resumed run"
  same_frames "whole-$backend" "cut-$backend" 7 || fail "$backend: resumed trajectory differs from the uninterrupted one"
  [ "$(grep -c '"balance_residual"' "cut-$backend/summary.json")" -eq 3 ] || fail "$backend: expected the run's and two members' balances"
  for key in '"max"' '"max_compression_m"' '"balance_residual"' '"total"' '"elastic_normal"' '"dissipated_damping"'; do
    cmp -s <(grep "$key" "whole-$backend/summary.json") <(grep "$key" "cut-$backend/summary.json") ||
      fail "$backend: the resumed run's summary differs in $key: $(grep "$key" "cut-$backend/summary.json" | head -2)"
  done
  echo "resume reproduces the uninterrupted run on $backend"
done
"$dustagg" run --resume nothing-here > /dev/null 2> err && fail "resuming nothing succeeded"
grep -q "no interrupted run" err || fail "resuming nothing does not say why"
echo ok
