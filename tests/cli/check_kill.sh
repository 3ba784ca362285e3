#!/usr/bin/env bash
# A run killed with SIGKILL (no chance to clean up) leaves no complete-looking output and no
# half-written checkpoint; resuming it gives the same final frame, bit for bit, as a run never killed.
set -eu
dustagg=$1; work=$2; scene=$3
rm -rf "$work"; mkdir -p "$work"; cd "$work"
fail() { echo "FAIL: $*"; exit 1; }
args=(run "$scene" --set run.steps=1500 --set run.output_every=250 --backend reference --checkpoint-every 100)
"$dustagg" "${args[@]}" --output whole > /dev/null 2>&1 || fail "the uninterrupted run failed"
"$dustagg" "${args[@]}" --output killed > /dev/null 2>&1 &
pid=$!
# Kill it a moment after its first checkpoint past step 0 (the one that marks the directory resumable;
# the step-0 checkpoint does not, and on a loaded machine step 100 may come seconds after it).
for _ in $(seq 1 600); do
  [ -e .killed.partial/.resumable ] && break
  sleep 0.1
done
sleep 1
kill -9 "$pid" 2>/dev/null || fail "the run ended before it could be killed (make it longer)"
wait "$pid" 2>/dev/null || true
[ -e killed ] && fail "a killed run left a complete-looking output"
ls -a .killed.partial | grep -q "^\.checkpoint.h5.partial" && echo "(a staged checkpoint was being written; it is ignored)"
"$dustagg" run --resume killed > /dev/null 2> err || fail "resume after the kill failed: $(cat err)"
"$dustagg" export whole/trajectory.h5 --frame 6 --format csv --output a.csv
"$dustagg" export killed/trajectory.h5 --frame 6 --format csv --output b.csv
cmp -s <(tail -n +2 a.csv) <(tail -n +2 b.csv) || fail "the resumed run's last frame differs from the uninterrupted run's"
echo ok
