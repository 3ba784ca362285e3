#!/usr/bin/env bash
# generate -> analyze -> render -> export round trip: the analysis of the written file equals the
# generator's report, the picture is a PNG of the requested width, exports have one row per monomer.
set -eu
dustagg=$1; work=$2
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
"$dustagg" generate bam1 --n 300 --seed 3 --output "$work/s.h5" --json > "$work/generate.json"
"$dustagg" analyze "$work/s.h5" --json > "$work/analyze.json"
n=$(grep -o '"n_monomers":[0-9]*' "$work/generate.json" | cut -d: -f2)
[ "$(grep -o '"n_monomers":[0-9]*' "$work/analyze.json" | cut -d: -f2)" = "$n" ] || fail "analyze disagrees on n_monomers"
grep -o '"coordination_number":[0-9.e+-]*' "$work/generate.json" > "$work/c1"
grep -o '"coordination_number":[0-9.e+-]*' "$work/analyze.json" > "$work/c2"
cmp -s "$work/c1" "$work/c2" || fail "analyze disagrees on the coordination number"
"$dustagg" render "$work/s.h5" --output "$work/s.png" --width 200 --color-by fragment > /dev/null
[ "$(head -c 8 "$work/s.png" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ] || fail "not a PNG"
[ "$(od -An -tu1 -j16 -N4 "$work/s.png" | awk '{print $1*16777216+$2*65536+$3*256+$4}')" = "200" ] || fail "PNG width is not 200"
"$dustagg" export "$work/s.h5" --format csv --output "$work/s.csv"
[ "$(grep -vc '^#' "$work/s.csv")" = "$((n + 1))" ] || fail "CSV does not have one row per monomer plus a header"
"$dustagg" export "$work/s.h5" --format xyz --output "$work/s.xyz"
[ "$(head -1 "$work/s.xyz")" = "$n" ] || fail "XYZ count line"
[ "$(wc -l < "$work/s.xyz")" = "$((n + 2))" ] || fail "XYZ does not have one line per monomer"
if "$dustagg" generate bam1 --n 300 --output "$work/s.h5" 2> "$work/err"; then fail "existing sample overwritten"; fi
grep -q "exists" "$work/err" || fail "refusal does not say why"
ls -a "$work" | grep -q partial && fail "a staging file was left behind"
echo ok
