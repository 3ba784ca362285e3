#!/usr/bin/env bash
# NaN injected into one particle mid-run: the run stops with an error naming the particle and the
# step, leaves no complete-looking output, and keeps the last good checkpoint, from which the run
# resumes and completes.
set -eu
dustagg=$1; work=$2; scene=$3
rm -rf "$work"; mkdir -p "$work"; cd "$work"
fail() { echo "FAIL: $*"; exit 1; }
set +e
"$dustagg" run "$scene" --set run.steps=60 --set run.output_every=10 --backend reference --output nan \
  --checkpoint-every 20 --inject-nan 47 3 > /dev/null 2> err
status=$?
set -e
[ "$status" -ne 0 ] || fail "a NaN did not stop the run"
grep -q "particle 3 at step 48" err || fail "the error does not name particle 3 and step 48: $(cat err)"
grep -q "last good checkpoint" err || fail "the error does not point to the checkpoint: $(cat err)"
[ -e nan ] && fail "a failed run left a complete-looking output"
[ -s .nan.partial/checkpoint.h5 ] || fail "no checkpoint kept"
"$dustagg" run --resume nan > /dev/null 2> err || fail "resuming from the last good checkpoint failed: $(cat err)"
[ -s nan/summary.json ] || fail "the resumed run did not complete"
echo ok
