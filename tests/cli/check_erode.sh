#!/usr/bin/env bash
# An erosion sweep stopped after its first run and resumed gives the same results table as an
# uninterrupted sweep (every column but the wall time), redoes no finished run, and leaves no
# complete-looking output while interrupted; dustagg plot then draws the figures. With --jobs the stop
# is refused (only the one-process loop counts its runs).
set -eu
dustagg=$1; work=$2; sweep=$3
rm -rf "$work"; mkdir -p "$work"; cd "$work"
fail() { echo "FAIL: $*"; exit 1; }
without_wall_time() {  # the CSV without its wall_time_s column (no field of these tables holds a comma)
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "wall_time_s") k = i }
           { out = ""; for (i = 1; i <= NF; i++) if (i != k) out = out (out == "" ? "" : ",") $i; print out }' "$1"
}
"$dustagg" erode "$sweep" --backend reference --output whole > /dev/null 2>&1 || fail "the uninterrupted sweep failed"
set +e
"$dustagg" erode "$sweep" --backend reference --output workers --stop-after-runs 1 --jobs 2 > /dev/null 2> err
status=$?
set -e
[ "$status" -ne 0 ] || fail "--stop-after-runs with --jobs was accepted (the workers do not stop)"
grep -q -- "--stop-after-runs .*--jobs" err || fail "the refusal of --stop-after-runs with --jobs names neither: $(cat err)"
ls -a | grep -q workers && fail "the refused sweep left an output"
set +e
"$dustagg" erode "$sweep" --backend reference --output cut --stop-after-runs 1 > /dev/null 2> err
status=$?
set -e
[ "$status" -eq 3 ] || fail "the interrupted sweep exited with $status: $(cat err)"
[ -e cut ] && fail "an interrupted sweep left a complete-looking output"
finished=$(ls .cut.partial/runs/*.json | wc -l)
[ "$finished" -eq 1 ] || fail "expected one finished run after the interruption, found $finished"
stamp=$(stat -c %Y .cut.partial/runs/*.json)
sleep 1
"$dustagg" erode --resume cut > /dev/null 2> err || fail "resume failed: $(cat err)"
grep "^dustagg erode: launch" err | grep -q -- "-s1" && fail "the resumed sweep redid the finished first run"
grep -q "^dustagg erode: launch 1 of 2 on reference: .*-s2$" err || fail "the resumed sweep did not run the second run: $(cat err)"
[ "$(stat -c %Y cut/runs/$(basename "$(ls cut/runs/*-s1.json)"))" -eq "$stamp" ] || fail "the finished run's file was rewritten"
cmp -s <(without_wall_time whole/results.csv) <(without_wall_time cut/results.csv) || fail "resumed table differs from the uninterrupted one"
[ "$(wc -l < whole/results.csv)" -eq 3 ] || fail "expected a header and two rows"
for f in results.h5 fits.json fits.csv; do [ -s "whole/$f" ] || fail "missing $f"; done
"$dustagg" plot whole > /dev/null || fail "plot failed"
[ -s whole/figures/epsilon_vs_velocity.png ] || fail "no epsilon figure"
ls whole/figures/*before.png > /dev/null 2>&1 || fail "no before/after renders"
echo ok
