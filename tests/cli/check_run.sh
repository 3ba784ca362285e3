#!/usr/bin/env bash
# dustagg run writes trajectory.h5, trajectory.xdmf, summary.json and the scene as run (scene.toml, its
# --set overrides applied, which reruns the same run); refuses an existing directory;
# the Kokkos backends follow the reference's trajectory to the bit (they sum forces in the same order),
# so the final positions and velocities are identical. (Energies may differ in the last digit: they are
# parallel reductions, whose order depends on the threads.)
set -eu
dustagg=$1; work=$2; examples=$3
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
"$dustagg" run "$examples/cake_bombardment.toml" --set run.steps=40 --set projectiles.speed_m_s=20.0 --output "$work/ref" > /dev/null 2>&1
for f in trajectory.h5 trajectory.xdmf summary.json scene.toml; do [ -s "$work/ref/$f" ] || fail "no $f"; done
grep -q '"projectiles.speed_m_s=20.0"' "$work/ref/summary.json" || fail "summary does not record the --set overrides"
grep -q '^speed_m_s = 20' "$work/ref/scene.toml" || fail "scene.toml does not hold the overridden value"
# The recorded scene reruns the run: the same final state, to the bit.
cp "$work/ref/scene.toml" "$work/again.toml"
"$dustagg" run "$work/again.toml" --output "$work/again" > /dev/null 2>&1 || fail "the recorded scene does not run"
"$dustagg" export "$work/again/trajectory.h5" --format csv --output "$work/again.csv"
grep -q '"backend": "reference"' "$work/ref/summary.json" || fail "summary does not name the backend"
grep -q 'particle_steps_per_s' "$work/ref/summary.json" || fail "summary has no throughput"
grep -q '"max_compression_over_delta0"' "$work/ref/summary.json" || fail "summary has no largest compression"
grep -q 'Polyvertex' "$work/ref/trajectory.xdmf" || fail "XDMF has no point topology"
if "$dustagg" run "$examples/cake_bombardment.toml" --set run.steps=5 --output "$work/ref" 2> "$work/err"; then fail "existing output overwritten"; fi
grep -q "exists" "$work/err" || fail "refusal does not say why"
"$dustagg" export "$work/ref/trajectory.h5" --format csv --output "$work/ref.csv"
cmp -s <(tail -n +2 "$work/ref.csv") <(tail -n +2 "$work/again.csv") || fail "the recorded scene gives another run"
# A trajectory as a scene's sample: its last frame, at rest, with a warning that its velocities are not used.
sed -e 's|^generator = .*|file = "'"$work"'/ref/trajectory.h5"|' -e '/^n = \|^base_um = \|^seed = 3/d' "$examples/cake_bombardment.toml" > "$work/from_trajectory.toml"
"$dustagg" run "$work/from_trajectory.toml" --set run.steps=5 --output "$work/from_trajectory" > /dev/null 2> "$work/err" ||
  fail "a trajectory as the sample does not run: $(cat "$work/err")"
grep -q "holds velocities (up to 20 m/s); a run starts its sample at rest" "$work/err" || fail "no warning that the sample's velocities are unused: $(cat "$work/err")"
# An ensemble reports each member's energy balance: the members' ledgers add up to the run's.
"$dustagg" run "$examples/cake_bombardment.toml" --set run.steps=40 --set ensemble.members=2 --output "$work/members" > /dev/null 2>&1 ||
  fail "an ensemble of two does not run"
python3 - "$work/members/summary.json" <<'PY' || fail "the members' energies do not add up to the run's"
import json, sys
s = json.load(open(sys.argv[1]))
members = s["members"]
assert len(members) == 2, len(members)
for when in ("at_start", "final"):
    whole = s["energy_J"][when]["total"]
    parts = sum(m["energy_J"][when]["total"] for m in members)
    assert abs(parts - whole) <= 1e-12 * abs(whole), (when, parts, whole)  # two sums of the same terms, rounding apart
    assert all(0.0 < m["energy_J"][when]["total"] < whole for m in members), when
assert all(abs(m["energy_J"]["balance_residual"]) < 1e-2 for m in members)
PY
for backend in $("$dustagg" info --json | grep -o '"kokkos-[a-z]*"' | tr -d '"' | grep -v cuda | grep -v hip); do
  "$dustagg" run "$examples/cake_bombardment.toml" --set run.steps=40 --set projectiles.speed_m_s=20.0 --backend "$backend" --output "$work/$backend" > /dev/null 2>&1
  "$dustagg" export "$work/$backend/trajectory.h5" --format csv --output "$work/$backend.csv"
  cmp -s <(tail -n +2 "$work/ref.csv") <(tail -n +2 "$work/$backend.csv") || fail "$backend final positions differ from the reference"
  echo "compared $backend with reference"
done
echo ok
