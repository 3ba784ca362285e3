#!/usr/bin/env bash
# A sample too large for the engine's memory space (the host's here, capped with ulimit -v the way a
# GPU's memory is fixed): a one-line error naming the engine, the particles and the bytes its storage
# needs, with what to run instead; a non-zero exit, and no output left behind. The cap (250 MB) holds
# the program and the sample (under 80 MB measured) but not the engine's 0.42 GB for 1e5 monomers.
set -u
dustagg=$1; out=$2; scene=$3
rm -rf "$out" "$(dirname "$out")/.$(basename "$out").partial"
mkdir -p "$(dirname "$out")"
ulimit -v 250000
exec "$(dirname "$0")/expect_error.sh" "kokkos-serial engine cannot hold 100010 particles: its storage needs about" "$out" \
  "$dustagg" run "$scene" --set sample.n=100000 --set run.steps=1 --backend kokkos-serial --output "$out"
