#!/usr/bin/env bash
# The kernel timer (bench/kernel_times.cpp) times what a run does: loaded into `dustagg run` of 40 steps
# on kokkos-serial it must list one corrector call a step (scalar or in lanes) and one predictor call
# (the first step's; each corrector predicts the next step), kernel times that fit in the whole, and
# leave no temporary file.
set -eu
build=$1; examples=$2; work=$3
rm -rf "$work"; mkdir -p "$work"
"$(dirname "$0")/with_kernel_times.sh" "$build" "$work/times.csv" "$build/apps/dustagg/dustagg" run \
  "$examples/cake_bombardment.toml" --set run.steps=40 --backend kokkos-serial --output "$work/run" >/dev/null
[ ! -e "$work/times.csv.part" ] || { echo "FAIL: the temporary file is left"; exit 1; }
python3 - "$work/times.csv" <<'PY'
import csv, sys
rows = {(r["kind"], r["name"]): r for r in csv.DictReader(open(sys.argv[1]))}
calls = lambda name: int(rows[("kernel", name)]["calls"]) if ("kernel", name) in rows else 0
# The corrector is correct_in_lanes where a register holds four doubles (kernels/lane_batch.hpp).
correctors = calls("dustagg::correct") + calls("dustagg::correct_in_lanes")
assert correctors == 40, correctors
assert calls("dustagg::predict") == 1, calls("dustagg::predict")
total = float(rows[("total", "initialise to finalise")]["seconds"])
host = float(rows[("host", "outside kernels, copies and fences")]["seconds"])
kernels = sum(float(r["seconds"]) for (kind, _), r in rows.items() if kind == "kernel")
# Kernels do not overlap on a host backend, so their sum fits in the whole, beside the host's time.
assert 0 < kernels <= total and 0 <= host <= total, (kernels, host, total)
print("kernel times: consistent")
PY
