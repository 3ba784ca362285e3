#!/usr/bin/env bash
# Which passes of an erosion run do not divide among OpenMP threads: runs `dustagg erode SWEEP` on
# kokkos-openmp with 1 and with N threads, alternately for ROUNDS rounds, each with the kernel timer
# (bench/kernel_times.cpp) loaded, and prints per kernel the median seconds, the speed-up and the time
# lost against a perfect division (bench/kernel_times.py).
# Usage: bench/thread_scaling.sh BUILD_DIR SWEEP [ROUNDS=3] [THREADS=2]
#   BUILD_DIR: a build with Kokkos OpenMP (apps/dustagg/dustagg and bench/dustagg_kernel_times.so).
set -euo pipefail
build=${1:?usage: thread_scaling.sh BUILD_DIR SWEEP [ROUNDS] [THREADS]}
sweep=${2:?usage: thread_scaling.sh BUILD_DIR SWEEP [ROUNDS] [THREADS]}
rounds=${3:-3}
threads=${4:-2}
here=$(cd "$(dirname "$0")" && pwd)
dustagg=$build/apps/dustagg/dustagg
[ -x "$dustagg" ] || { echo "thread_scaling: no $dustagg" >&2; exit 2; }
"$dustagg" info | grep -q kokkos-openmp || { echo "thread_scaling: $build has no kokkos-openmp backend" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for round in $(seq "$rounds"); do
  for t in 1 "$threads"; do
    OMP_PROC_BIND=false "$here/with_kernel_times.sh" "$build" "$work/t${t}_r$round.csv" \
      "$dustagg" erode "$sweep" --backend kokkos-openmp --threads "$t" --output "$work/run" --overwrite \
      >"$work/log" 2>&1 || { cat "$work/log" >&2; exit 1; }
  done
done
python3 "$here/kernel_times.py" "$threads" "$work"/t1_r*.csv -- "$work"/t${threads}_r*.csv
