#!/usr/bin/env bash
# `dustagg pair --output DIR` writes exactly trajectory.h5 and summary.json, and refuses an existing DIR.
set -eu
dustagg=$1; work=$2
rm -rf "$work"; mkdir -p "$work"
"$dustagg" pair --speed 1 --output "$work/run" --json > "$work/stdout.json"
[ -s "$work/run/trajectory.h5" ] || { echo "FAIL: no trajectory.h5"; exit 1; }
[ -s "$work/run/summary.json" ] || { echo "FAIL: no summary.json"; exit 1; }
[ "$(ls "$work/run" | wc -l)" -eq 2 ] || { echo "FAIL: unexpected files: $(ls "$work/run")"; exit 1; }
grep -q '"outcome"' "$work/stdout.json" || { echo "FAIL: no JSON report"; exit 1; }
if "$dustagg" pair --speed 1 --output "$work/run" 2>"$work/err"; then echo "FAIL: existing directory overwritten"; exit 1; fi
grep -q "exists" "$work/err" || { echo "FAIL: refusal does not say why: $(cat "$work/err")"; exit 1; }
"$dustagg" pair --speed 1 --output "$work/run" --overwrite > /dev/null
echo "ok"
