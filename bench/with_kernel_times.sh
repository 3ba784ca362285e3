#!/usr/bin/env bash
# Runs COMMAND with the kernel timer (bench/kernel_times.cpp) loaded into its Kokkos; the timer writes its
# CSV to OUT when the command finalises Kokkos.
# Usage: bench/with_kernel_times.sh BUILD_DIR OUT.csv COMMAND [ARGS...]
set -euo pipefail
build=${1:?usage: with_kernel_times.sh BUILD_DIR OUT.csv COMMAND [ARGS...]}
out=${2:?usage: with_kernel_times.sh BUILD_DIR OUT.csv COMMAND [ARGS...]}
shift 2
tool=$(cd "$build/bench" && pwd)/dustagg_kernel_times.so
[ -f "$tool" ] || { echo "with_kernel_times: no $build/bench/dustagg_kernel_times.so" >&2; exit 2; }
# Kokkos 3 reads KOKKOS_PROFILE_LIBRARY; Kokkos 4 reads KOKKOS_TOOLS_LIBS (and warns about the old name).
if "$build/apps/dustagg/dustagg" info | grep -q '^Kokkos 3\.'; then variable=KOKKOS_PROFILE_LIBRARY; else variable=KOKKOS_TOOLS_LIBS; fi
exec env "$variable=$tool" DUSTAGG_KERNEL_TIMES="$out" "$@"
