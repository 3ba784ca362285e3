#!/usr/bin/env bash
# Runs a dustagg command that must fail: checks a non-zero exit, a one-line error on stderr that
# contains the expected text, and that no output directory was left behind.
# Usage: expect_error.sh EXPECTED_TEXT OUTPUT_DIR_OR_- COMMAND...
set -u
expected=$1; output_dir=$2; shift 2
stderr_file=$(mktemp)
"$@" >/dev/null 2>"$stderr_file"
status=$?
message=$(cat "$stderr_file"); rm -f "$stderr_file"
fail() { echo "FAIL: $*"; echo "command: $*"; echo "stderr: $message"; exit 1; }
[ "$status" -ne 0 ] || fail "exit status 0 for bad input"
[ "$(printf '%s\n' "$message" | grep -c .)" -eq 1 ] || fail "error is not exactly one line"
case "$message" in *"$expected"*) ;; *) fail "error does not mention '$expected'" ;; esac
if [ "$output_dir" != "-" ] && [ -e "$output_dir" ]; then fail "output directory $output_dir was left behind"; fi
if [ "$output_dir" != "-" ] && ls -a "$(dirname "$output_dir")" | grep -q "^\.$(basename "$output_dir")\.partial"; then
  fail "a staging directory was left behind"
fi
echo "ok: $message"
