#!/usr/bin/env bash
# The instruction set a build targets (backends/cpu_target.cmake), on a CPU that lacks it: the program is
# run under QEMU's user-mode emulator as an x86-64 of 2008 (Nehalem: SSE4.2, no AVX). A build for
# x86-64-v3 or native must stop at once with one error naming AVX2 and the way out, and write nothing;
# a generic build must run as usual there. `dustagg info` must name the target the build chose.
set -eu
dustagg=$1; target=$2; work=$3
fail() { echo "FAIL: $*"; exit 1; }
[ "$(uname -m)" = x86_64 ] || { echo "skipped: not an x86-64 machine"; exit 0; }
command -v qemu-x86_64 > /dev/null || fail "qemu-x86_64 is missing (Debian's qemu-user, in .ci/debian-packages)"
rm -rf "$work"; mkdir -p "$work"; cd "$work"
"$dustagg" info | head -1 | grep -q "host code for $target)" || fail "dustagg info does not name the target $target: $("$dustagg" info | head -1)"
set +e
qemu-x86_64 -cpu Nehalem "$dustagg" pair --speed 1 --output pair > out 2> err
status=$?
set -e
if [ "$target" = generic ]; then
  [ "$status" -eq 0 ] || fail "a generic build did not run on an x86-64 without AVX (exit $status): $(cat err)"
  [ -s pair/summary.json ] || fail "the generic build's run wrote no summary"
else
  [ "$status" -eq 1 ] || fail "a build for $target exited $status on a CPU without AVX, not 1 with a message: $(cat err)"
  [ "$(wc -l < err)" -eq 1 ] || fail "expected one line of error: $(cat err)"
  grep -q "^dustagg: error: this program was built for $target CPUs, and this CPU lacks:.* avx2" err || fail "the error does not name avx2: $(cat err)"
  grep -q "DUSTAGG_CPU=generic" err || fail "the error does not give the way out: $(cat err)"
  [ -e pair ] && fail "the stopped run left output"
fi
echo ok
