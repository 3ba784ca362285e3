"""What `dustagg erode` counts and fits when runs end before their projectiles arrive: such projectiles
are unresolved (not bounced), the barrages are left out of the fits with a warning and a note, and no
file holds a NaN."""
import csv
import json
import subprocess
from pathlib import Path

import dustagg

SWEEPS = Path(__file__).resolve().parent.parent / "data" / "sweeps"


def erode(dustagg_exe, sweep, out, *extra):
    return subprocess.run([dustagg_exe, "erode", SWEEPS / sweep, "--backend", "kokkos-serial", "--output", out, *extra],
                          capture_output=True, text=True, timeout=120)


def test_projectiles_that_never_arrive_are_unresolved_and_left_out_of_the_fits(dustagg_exe, tmp_path):
    done = erode(dustagg_exe, "too_short.toml", tmp_path / "out")
    assert done.returncode == 0, done.stderr
    table = dustagg.read_results(tmp_path / "out")
    assert set(table["ended_by"]) == {"max_duration"}
    assert set(table["unresolved_projectile_monomers"]) == {2.0}  # both projectiles of every barrage
    assert set(table["bounced_projectile_monomers"]) == {0.0}
    # Nothing arrived: each target is one piece, and the unresolved projectiles are listed nowhere.
    assert all(dustagg.fragment_sizes(text) == [int(n)] for text, n in zip(table["fragment_sizes"], table["n_target"]))
    assert all(dustagg.fragment_sizes(text) == [] for text in table["bounced_fragment_sizes"])
    assert "4 barrage(s) left out of the fits" in done.stderr and "run.fit_unresolved" in done.stderr
    (fit,) = dustagg.read_fits(tmp_path / "out").epsilon
    assert fit.rows_left_out == 4 and not fit.has_line and "never arrived" in fit.note
    for name in ("fits.csv", "fits.json", "results.csv"):
        assert "nan" not in (tmp_path / "out" / name).read_text().lower(), name


def test_fit_unresolved_fits_them_and_an_empty_cell_replaces_an_undefined_crossing(dustagg_exe, tmp_path):
    sweep = tmp_path / "fit_them.toml"
    sweep.write_text((SWEEPS / "too_short.toml").read_text() + "fit_unresolved = true\n")
    done = subprocess.run([dustagg_exe, "erode", sweep, "--backend", "kokkos-serial", "--output", tmp_path / "out"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert "left out" not in done.stderr
    with open(tmp_path / "out" / "fits.json") as f:
        (fit,) = json.load(f)["epsilon_vs_velocity"]
    # Nothing arrived, so epsilon is 0 at both speeds: a line of slope 0, which never crosses zero.
    assert fit["rows_left_out"] == 0 and fit["a_per_m_s"] == 0.0 and fit["v_AE_m_s"] is None
    assert "no crossing" in fit["note"]
    with open(tmp_path / "out" / "fits.csv", newline="") as f:
        (row,) = csv.DictReader(f)
    assert row["v_AE_m_s"] == "" and row["v_AE_error_m_s"] == "" and "no crossing" in row["note"]


def test_a_cake_sweep_gives_each_cake_its_height_and_an_aggregate_sweep_none(cake_sweep, aggregate_sweep):
    table = dustagg.read_results(cake_sweep)
    run = "cake-viscoelastic-v10-N1-s1"
    before = dustagg.read_sample(cake_sweep / "runs" / f"{run}.before.h5")
    # The top of the highest monomer above the floor, as the side walls' height is set (placement.cpp).
    expected_um = 1e6 * (before.position_m[:, 1].max() + before.radius_m - before.floor_y_m)
    assert table["cake_height_um"][table["run"] == run][0] == expected_um  # results.h5 keeps the double
    for seed in (1.0, 2.0):  # each seed its own cake, the same at both speeds
        assert len(set(table.select(seed=seed)["cake_height_um"])) == 1
    assert len(set(table["cake_height_um"])) == 2
    assert "cake_height_um" not in dustagg.read_results(aggregate_sweep)
