#!/usr/bin/env bash
# --overwrite replaces only what dustagg wrote, and failed runs leave nothing that blocks the next one:
# the current directory, a folder of the user's, a scene file and a folder holding an input of the run
# are refused untouched by run, pair and erode; dustagg's own output is replaced whole; a run that fails
# before its first checkpoint leaves no staging directory; one killed before it does not count as an
# interrupted run.
set -u
dustagg=$1; work=$2; scene=$3; sweep=$4
rm -rf "$work"; mkdir -p "$work"; cd "$work"
fail() { echo "FAIL: $*"; exit 1; }
refused() {  # EXPECTED_TEXT COMMAND...: fails with one line naming the problem
  local expected=$1; shift
  "$@" > /dev/null 2> err && fail "accepted: $*"
  [ "$(grep -c . err)" -eq 1 ] || fail "not a one-line error for $*: $(cat err)"
  grep -q -- "$expected" err || fail "the error for $* does not say '$expected': $(cat err)"
}
cp "$scene" scene.toml
short=(--set run.steps=10 --set run.output_every=5)
mkdir user && echo "weeks of work" > user/thesis.tex
echo "notes" > notes.txt

for cmd in "run scene.toml ${short[*]}" "pair --speed 1" "erode $sweep"; do
  # shellcheck disable=SC2086
  refused "is the current directory" "$dustagg" $cmd --output . --overwrite
  # shellcheck disable=SC2086
  refused "was not written by dustagg" "$dustagg" $cmd --output user --overwrite
  # shellcheck disable=SC2086
  refused "is a file, not an output directory" "$dustagg" $cmd --output notes.txt --overwrite
done
[ "$(cat user/thesis.tex)" = "weeks of work" ] && [ -f notes.txt ] && [ -f scene.toml ] || fail "a user file was touched"
ls -a | grep -q partial && fail "a refused run left a staging directory: $(ls -a)"
(cd user && refused "is the current directory or holds it" "$dustagg" pair --speed 1 --output .. --overwrite)

# dustagg's own output is replaced, whole, by the new one; an input inside it is refused.
"$dustagg" run scene.toml "${short[@]}" --output out > /dev/null 2>&1 || fail "the first run failed"
[ -f out/.dustagg-output ] || fail "the output has no marker"
cp scene.toml out/input.toml
refused "an input of this run" "$dustagg" run out/input.toml "${short[@]}" --output out --overwrite
[ -f out/input.toml ] || fail "the refused overwrite removed the scene inside the output"
"$dustagg" run scene.toml --set run.steps=20 --set run.output_every=5 --output out --overwrite > /dev/null 2>&1 ||
  fail "overwriting dustagg's own output failed"
grep -q '"steps": 20' out/summary.json || fail "the output was not replaced by the new run"
[ -e out/input.toml ] && fail "the replaced output kept a file of the old one"
ls -a | grep -q partial && fail "the overwrite left a staging directory: $(ls -a)"

# A run that fails before its first checkpoint leaves nothing; the next run is not blocked.
refused "needs a cake" "$dustagg" run scene.toml "${short[@]}" --set 'effects.walls="box"' --output boxed
[ -e boxed ] || [ -e .boxed.partial ] && fail "the failed run left an output or a staging directory"
"$dustagg" run scene.toml "${short[@]}" --output boxed > /dev/null 2> err || fail "the next run was blocked: $(cat err)"

# A staging directory without a checkpoint (a run killed at its start) is not an interrupted run.
mkdir .killed.partial && : > .killed.partial/.lock
refused "nothing to resume" "$dustagg" run --resume killed
[ -e .killed.partial ] && fail "resume left the empty staging directory"
mkdir .killed.partial && : > .killed.partial/.lock
"$dustagg" run scene.toml "${short[@]}" --output killed > /dev/null 2> err || fail "a run killed at its start blocked the next: $(cat err)"
[ -f killed/summary.json ] || fail "the run after the killed one wrote no output"
echo ok
