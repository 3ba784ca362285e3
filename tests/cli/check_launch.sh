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
# A sweep stopped after its first launch of two goes on in launches of one (as after a launch too large
# for its device's memory): planned anew, the finished runs kept and not run again, the same table.
runs=$(column alone/results.csv run | sort -u | wc -l)
if [ "$runs" -ge 3 ]; then
  set +e
  "$dustagg" erode "$sweep" --backend kokkos-serial --output replanned --members-per-launch 2 --stop-after-runs 1 > /dev/null 2> err
  status=$?
  set -e
  [ "$status" -eq 3 ] || fail "the interrupted sweep exited with $status: $(cat err)"
  [ "$(ls .replanned.partial/runs/*.json | wc -l)" -eq 2 ] || fail "expected the two runs of the first launch finished"
  "$dustagg" erode --resume replanned --members-per-launch 1 > /dev/null 2> err || fail "the resume in launches of one failed: $(cat err)"
  grep -q "launches planned anew, up to 1 runs each (were 2)" err || fail "the resume did not say it planned anew: $(cat err)"
  [ "$(grep -c '^dustagg erode: launch ' err)" -eq "$((runs - 2))" ] ||
    fail "the resume ran other launches than those of the unfinished runs: $(grep '^dustagg erode: launch ' err)"
  [ "$(column replanned/results.csv launch_size | sort | uniq -c | awk '{ print $2 ":" $1 }' | tr '\n' ' ')" = "1:$((runs - 2)) 2:2 " ] ||
    fail "launch sizes of the replanned sweep: $(column replanned/results.csv launch_size | tr '\n' ' ')"
  cmp -s <(without alone/results.csv "wall_time_s launch_size") <(without replanned/results.csv "wall_time_s launch_size") ||
    fail "the table of the replanned sweep differs from the one of the runs alone"
fi
echo ok
