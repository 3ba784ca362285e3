#!/usr/bin/env bash
# The one-shot GPU check (issue 15): on a machine with one GPU, in under 8 minutes, everything we need
# to know about the device backend, in one JSON and one Markdown table.
#
#   1. the device backend's equivalence tests against the reference (and the device cell-list test);
#   2. kernel benchmarks: full step, forces and contact rebuild on PCA and BAM2 at 1e4, 1e5 and 1e6 monomers;
#   3. ensembles of 1, 16 and 128 members of a 1e4 PCA sample in one launch (member-steps/s);
#   4. a paper-scale erosion launch (1e5-monomer RBD cake in its walls, 100 projectiles at 15 m/s):
#      steps/s and the hours a paper-length run (120 us) would take.
#
# Usage, from the checkout:
#   bench/gpu_check.sh [--prebuilt DIR] [--output DIR] [--backend NAME] [--quick]
#     --prebuilt DIR  run only, from a build folder (build-cuda/) or a kit of ../shared/tools/pack-for-gpu.sh
#                     (a folder with run and bin/); without it the script builds build-cuda/ first with the
#                     README's command (needs Kokkos_ROOT pointing at a Kokkos with CUDA, and our libraries)
#     --output DIR    where the results go (default gpu_check-DATE/; created, must not exist)
#     --backend NAME  the backend to check (default: the build's kokkos-cuda or kokkos-hip)
#     --quick         smallest sizes only, a few seconds per benchmark (a smoke run, e.g. on a CPU backend)
# Exit status: 0 when every step ran and every test passed; 1 when a step failed (the tables say which);
# 2 for bad usage; 3 when what the check needs is missing (it says what).
set -uo pipefail

prebuilt="" output="" backend="" quick=0
while [ $# -gt 0 ]; do
  case $1 in
    --prebuilt) prebuilt=${2:?--prebuilt needs a folder}; shift 2 ;;
    --output) output=${2:?--output needs a folder}; shift 2 ;;
    --backend) backend=${2:?--backend needs a name}; shift 2 ;;
    --quick) quick=1; shift ;;
    -h|--help) sed -n '2,20p' "$0"; exit 0 ;;
    *) echo "gpu_check: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
here=$(cd "$(dirname "$0")" && pwd)
lacks() { echo "gpu_check: cannot run: $*" >&2; exit 3; }

# ---- the programs -----------------------------------------------------------------------------------
if [ -z "$prebuilt" ]; then
  command -v cmake >/dev/null || lacks "no cmake on this machine (or give --prebuilt DIR)"
  command -v nvcc >/dev/null || lacks "no nvcc on this machine (or give --prebuilt DIR)"
  [ -n "${Kokkos_ROOT:-}" ] || lacks "no Kokkos: set Kokkos_ROOT to a Kokkos 4 built with CUDA (or give --prebuilt DIR)"
  (cd "$here/.." && cmake --preset cuda -DKokkos_ROOT="$Kokkos_ROOT" && cmake --build --preset cuda -j"$(nproc)") ||
    lacks "the CUDA build failed (see above; a machine without our libraries needs --prebuilt DIR)"
  prebuilt="$here/../build-cuda"
fi
[ -d "$prebuilt" ] || lacks "no folder $prebuilt"
prebuilt=$(cd "$prebuilt" && pwd)
program() {  # the path, or a runner command, of one program of the build or kit
  if [ -x "$prebuilt/run" ] && [ -d "$prebuilt/bin" ]; then
    [ -x "$prebuilt/bin/$1" ] && echo "$prebuilt/run $1"
  else
    local found
    found=$(find "$prebuilt" -type f -perm -u+x -name "$1" -not -path '*/CMakeFiles/*' | head -n 1)
    [ -n "$found" ] && echo "$found"
  fi
}
app=$(program dustagg) || lacks "no dustagg program in $prebuilt"
tests=$(program dustagg_kokkos_tests) || lacks "no dustagg_kokkos_tests program in $prebuilt"
bench=$(program dustagg_bench_kernels) || lacks "no dustagg_bench_kernels program in $prebuilt"
backends=$($app info | sed -n 's/^backends: //p') || lacks "$app does not run here (the loader says why above: on a machine without our libraries use a kit of ../shared/tools/pack-for-gpu.sh; a kit of a CUDA build needs the GPU driver's libcuda)"
if [ -z "$backend" ]; then
  for b in kokkos-cuda kokkos-hip; do [[ ", $backends, " == *", $b, "* ]] && backend=$b; done
  [ -n "$backend" ] || lacks "this build has no GPU backend (backends: $backends); build with the cuda or hip preset"
fi
[[ ", $backends, " == *", $backend, "* ]] || lacks "backend $backend is not in this build (backends: $backends)"
if [ "$backend" = kokkos-cuda ]; then
  command -v nvidia-smi >/dev/null && nvidia-smi -L | grep -q GPU || lacks "no NVIDIA GPU visible (nvidia-smi -L lists none)"
fi

output=${output:-gpu_check-$(date -u +%Y%m%dT%H%M%SZ)}
[ -e "$output" ] && { echo "gpu_check: $output exists; give another --output" >&2; exit 2; }
mkdir -p "$output" && output=$(cd "$output" && pwd)
exec > >(tee "$output/log.txt") 2>&1
echo "gpu_check: backend $backend, programs from $prebuilt, results in $output"

# ---- what ran where -----------------------------------------------------------------------------------
{
  echo "date_utc=$(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "commit=$(git -C "$here/.." rev-parse --short HEAD 2>/dev/null || echo unknown)"
  echo "backend=$backend"
  echo "host=$(hostname)"
  echo "cpu=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
  command -v nvidia-smi >/dev/null && echo "gpu=$(nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader | head -n 1)"
  echo "quick=$quick"
} > "$output/machine.txt"
$app info > "$output/info.txt" 2>&1

# The steps' time limits (180 + 180 + 60 + 50 s, and the kernel breakdown only in what is left of 470 s)
# add up to under 8 minutes: the check's promise.
status=0
step() {  # name seconds command...: runs one step under a time limit, records its exit status
  local name=$1 limit=$2; shift 2
  local t0=$SECONDS
  echo "== $name (at most ${limit} s)"
  timeout "$limit" "$@"
  local rc=$?
  echo "$name rc=$rc seconds=$((SECONDS - t0))" >> "$output/steps.txt"
  [ $rc -eq 0 ] || { echo "== $name FAILED (exit $rc)"; status=1; }
}

# ---- 1. equivalence --------------------------------------------------------------------------------------
# The test program runs every backend of the build; the filter keeps the backend's instances and the
# suites that run on the default execution space or the build's last backend (the device in a GPU build).
step equivalence 180 $tests --gtest_filter="Backends/Equivalence.*/${backend//-/_}:NeighbourSearch.*:PhysicsInKokkos.*:StabilityKokkos.*:DeviceResidency.*" \
  --gtest_output="json:$output/equivalence.json"

# ---- 2-4. benchmarks ----------------------------------------------------------------------------------------
if [ $quick -eq 1 ]; then sizes='10000' members='1|16' min_time=0.01; else sizes='10000|100000|1000000' members='1|16|128' min_time=0.2; fi
kernels="^(step|forces|rebuild)/$backend/full_viscoelastic/(pca|bam2)/($sizes)\$"
ensembles="^ensemble/$backend/full_viscoelastic/pca10000/($members)\$"
launch="^erosion_(launch|check|state)/$backend/full_viscoelastic/rbd/$([ $quick -eq 1 ] && echo 10000 || echo 100000)\$"
step kernels 180 $bench --benchmark_filter="$kernels" --benchmark_min_time=$min_time \
  --benchmark_out="$output/kernels.json" --benchmark_out_format=json
step ensembles 60 $bench --benchmark_filter="$ensembles" --benchmark_min_time=$min_time \
  --benchmark_out="$output/ensembles.json" --benchmark_out_format=json
step erosion_launch 50 $bench --benchmark_filter="$launch" --benchmark_min_time=$([ $quick -eq 1 ] && echo 0.01 || echo 1) \
  --benchmark_out="$output/erosion_launch.json" --benchmark_out_format=json

# ---- 5. where the launch's step goes, kernel by kernel, if the time allows ----------------------------------
# The kernel timer (bench/kernel_times.cpp, in a kit's bin/) fences after each kernel, so it runs apart
# from the timed steps above, for a few steps, and only within the check's 8 minutes.
timer=$(find "$prebuilt" -name dustagg_kernel_times.so -not -path '*/CMakeFiles/*' | head -n 1)
left=$((470 - SECONDS))
if [ -z "$timer" ]; then
  echo "== launch_kernels skipped: no dustagg_kernel_times.so in $prebuilt"
elif [ $left -lt 20 ]; then
  echo "== launch_kernels skipped: ${left} s left of the check's time"
else
  # Kokkos 3 reads KOKKOS_PROFILE_LIBRARY, Kokkos 4 KOKKOS_TOOLS_LIBS.
  if grep -q '^Kokkos 3\.' "$output/info.txt"; then tools_variable=KOKKOS_PROFILE_LIBRARY; else tools_variable=KOKKOS_TOOLS_LIBS; fi
  step launch_kernels $((left < 40 ? left : 40)) env "$tools_variable=$timer" DUSTAGG_KERNEL_TIMES="$output/launch_kernels.csv" \
    $bench --benchmark_filter="^erosion_launch/$backend/full_viscoelastic/rbd/$([ $quick -eq 1 ] && echo 10000 || echo 100000)\$" \
    --benchmark_min_time=0.5
fi

# ---- the tables ---------------------------------------------------------------------------------------------
python3 "$here/gpu_check_summary.py" "$output" || status=1
echo "gpu_check: $([ $status -eq 0 ] && echo 'all steps ran' || echo 'a step FAILED'); $output/summary.md, $output/summary.json"
exit $status
