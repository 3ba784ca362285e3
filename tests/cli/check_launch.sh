#!/usr/bin/env bash
# The runs of a sweep advanced together by one engine (--members-per-launch) give the same results
# table as the runs one by one: every column but the wall time and the launch size, which must say
# that the runs shared a launch.
set -eu
dustagg=$1; work=$2; sweep=$3; members=$4
rm -rf "$work"; mkdir -p "$work"; cd "$work"
fail() { echo "FAIL: $*"; exit 1; }
without() {  # the CSV without the named columns (no field of these tables holds a comma)
  awk -F, -v drop="$2" 'NR == 1 { n = split(drop, d, " "); for (i = 1; i <= NF; i++) for (k = 1; k <= n; k++) if ($i == d[k]) skip[i] = 1 }
           { out = ""; for (i = 1; i <= NF; i++) if (!(i in skip)) out = out (out == "" ? "" : ",") $i; print out }' "$1"
}
column() {  # the values of one column
  awk -F, -v name="$2" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == name) k = i; next } { print $k }' "$1"
}
"$dustagg" erode "$sweep" --backend kokkos-serial --output alone > /dev/null 2> err || fail "the sweep failed: $(cat err)"
"$dustagg" erode "$sweep" --backend kokkos-serial --output together --members-per-launch "$members" > /dev/null 2> err ||
  fail "the sweep in launches of $members failed: $(cat err)"
[ "$(column alone/results.csv launch_size | sort -u)" = "1" ] || fail "runs one by one report another launch size"
[ "$(column together/results.csv launch_size | sort -u)" = "$members" ] ||
  fail "the runs did not share launches of $members: $(column together/results.csv launch_size | tr '\n' ' ')"
cmp -s <(without alone/results.csv "wall_time_s launch_size") <(without together/results.csv "wall_time_s launch_size") ||
  fail "the table of the shared launches differs from the one of the runs alone"
[ "$(wc -l < alone/results.csv)" -gt 2 ] || fail "expected at least two rows"
echo ok
