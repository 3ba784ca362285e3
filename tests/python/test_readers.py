"""Each reader on files the dustagg program wrote in this session, checked against a second, independent
reading of the same data (the CSV module, h5py, the run's own summary)."""
import csv
import json
import math

import h5py
import numpy as np
import pytest

import dustagg


def csv_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_results_table_is_the_same_from_h5_csv_and_run_files(aggregate_sweep, copy_of):
    from_h5 = dustagg.read_results(aggregate_sweep / "results.h5")
    from_csv = dustagg.read_results(aggregate_sweep / "results.csv")
    # A sweep in progress has only its finished runs' files: the same table must come from them.
    partial = copy_of(aggregate_sweep)
    (partial / "results.h5").unlink()
    (partial / "results.csv").unlink()
    from_runs = dustagg.read_results(partial)
    rows = csv_rows(aggregate_sweep / "results.csv")
    assert set(from_h5) == set(from_csv) == set(from_runs) == set(rows[0])
    assert from_h5.rows == from_csv.rows == from_runs.rows == len(rows) > 0
    order = np.argsort(from_runs["run"], kind="stable")  # run files are read in file-name order
    order_h5 = np.argsort(from_h5["run"], kind="stable")
    for name in from_h5:
        if from_h5[name].dtype.kind in "fi":
            assert from_runs[name].dtype == from_h5[name].dtype, name  # counts are integers in both
            # CSV cells carry 10 significant digits (results.cpp); the HDF5 and JSON files the full double.
            np.testing.assert_allclose(from_csv[name], from_h5[name], rtol=1e-9, atol=0, err_msg=name)
            np.testing.assert_array_equal(from_runs[name][order], from_h5[name][order_h5], err_msg=name)
        else:
            assert from_csv[name].tolist() == from_h5[name].tolist() == [r[name] for r in rows], name
            assert from_runs[name][order].tolist() == from_h5[name][order_h5].tolist(), name


def test_results_columns_carry_units_and_types(aggregate_sweep):
    table = dustagg.read_results(aggregate_sweep)
    assert table["velocity_m_s"].dtype == np.float64
    assert table["seed"].dtype == table["steps"].dtype == table["n_body"].dtype == np.int64  # counts and seeds
    assert table["target"].dtype.kind == "U"
    assert sorted(set(table["velocity_m_s"])) == [5.0, 10.0, 40.0]
    assert table.select(barrage=1.0).rows == 24  # 3 velocities x 4 sizes x 2 seeds, one first barrage each


def test_fits_match_the_csv_written_beside_them(aggregate_sweep):
    fits = dustagg.read_fits(aggregate_sweep)
    rows = csv_rows(aggregate_sweep / "fits.csv")
    assert len(fits.epsilon) == len(rows) == 4
    for fit, row in zip(fits.epsilon, rows):
        assert (fit.target, fit.variant, fit.projectile_size) == (row["target"], row["variant"], int(row["projectile_size"]))
        # fits.csv keeps 6 significant digits.
        for attribute, column in [("a_per_m_s", "a_per_m_s"), ("a_error_per_m_s", "a_error"), ("b", "b"),
                                  ("b_error", "b_error"), ("v_AE_m_s", "v_AE_m_s"), ("v_AE_error_m_s", "v_AE_error_m_s")]:
            assert getattr(fit, attribute) == pytest.approx(float(row[column]), rel=1e-5), attribute
    with open(aggregate_sweep / "fits.json") as f:
        crossover = json.load(f)["crossover_vs_size"]
    assert [c.target for c in fits.crossover] == [c["target"] for c in crossover]
    assert fits.crossover[0].has_power_law == ("c" in crossover[0])


def test_read_sweep_of_an_unfinished_sweep_has_no_fits(aggregate_sweep, copy_of):
    partial = copy_of(aggregate_sweep)
    for name in ("fits.json", "results.h5", "results.csv"):
        (partial / name).unlink()
    sweep = dustagg.read_sweep(partial)
    assert sweep.fits.epsilon == [] and sweep.results.rows > 0
    assert sweep.name == "figures_aggregate" and sweep.protocol == "aggregate"


def test_trajectory_agrees_with_its_summary_and_h5py(cake_run):
    summary = dustagg.read_summary(cake_run)
    t = dustagg.read_trajectory(cake_run / "trajectory.h5")
    assert t.frames == summary["frames"] == 4  # steps 0, 100, 200, 300
    assert t.particles == summary["particles"]
    assert t.position_m.shape == t.velocity_m_s.shape == t.angular_velocity_rad_s.shape == (4, summary["particles"], 3)
    assert t.orientation.shape == (4, summary["particles"], 4)
    np.testing.assert_array_equal(t.step, [0, 100, 200, 300])
    np.testing.assert_allclose(t.time_s, t.step * summary["dt_s"], rtol=1e-12)
    # The last frame is the final state: its energies are the summary's, channel by channel.
    assert set(t.energy_J) == set(summary["energy_J"]["final"]) - {"total"}
    for channel, values in t.energy_J.items():
        assert values[-1] == summary["energy_J"]["final"][channel], channel
    assert t.parameters["dt_s"] == summary["dt_s"]
    with h5py.File(cake_run / "trajectory.h5") as f:
        np.testing.assert_array_equal(t.position_m, f["particles/all/position/value"][()])
    # Projectiles move: the frames differ.
    assert not np.array_equal(t.position_m[0], t.position_m[-1])


def test_trajectory_frame_selection(cake_run):
    whole = dustagg.read_trajectory(cake_run / "trajectory.h5")
    last = dustagg.read_trajectory(cake_run / "trajectory.h5", frames=-1)
    some = dustagg.read_trajectory(cake_run / "trajectory.h5", frames=slice(1, None, 2))
    np.testing.assert_array_equal(last.position_m[0], whole.position_m[-1])
    np.testing.assert_array_equal(some.step, [100, 300])
    with pytest.raises(IndexError, match="has 4 frames"):
        dustagg.read_trajectory(cake_run / "trajectory.h5", frames=4)


def test_pair_summary_and_trajectory(pair_run):
    summary = dustagg.read_summary(pair_run / "summary.json")
    t = dustagg.read_trajectory(pair_run / "trajectory.h5")
    assert summary["outcome"] in ("stick", "bounce") and t.particles == 2
    # Frames every 1000 steps and the final state, which is what the summary describes.
    assert t.step.tolist() == [0, summary["steps"]] and 0 < summary["steps"] < 1000
    relative_speed = np.linalg.norm(t.velocity_m_s[-1, 0] - t.velocity_m_s[-1, 1])
    assert relative_speed == pytest.approx(summary["restitution"] * 5.0, rel=1e-12)
    assert t.parameters["speed_m_s"] == 5.0 and t.parameters["offset"] == pytest.approx(0.3)
    assert t.parameters["material"] == "silicate"


def test_sample_reader(sample_file, cake_run):
    s = dustagg.read_sample(sample_file)
    assert (s.kind, s.seed, s.particles) == ("bam2", 4, 300)
    assert s.radius_m == pytest.approx(0.6e-6) and s.floor_y_m is None  # silicate monomers, physics.md §1
    # Monomers of a generated sample touch at the equilibrium distance, so none is closer than 2r - delta0.
    d = np.linalg.norm(s.position_m[:, None, :] - s.position_m[None, :, :], axis=-1)
    assert d[np.triu_indices(300, 1)].min() > 1.99 * s.radius_m
    # A cake run's trajectory read as a sample: its last frame, a cake on its floor, with the sample's seed.
    last = dustagg.read_sample(cake_run / "trajectory.h5")
    assert last.kind == "rbd" and last.seed == 3 and last.floor_y_m is not None  # examples/cake_bombardment.toml
    np.testing.assert_array_equal(last.position_m, dustagg.read_trajectory(cake_run / "trajectory.h5").position_m[-1])


def test_readers_name_the_file_they_cannot_read(aggregate_sweep, tmp_path):
    with pytest.raises(FileNotFoundError, match="no results.h5, results.csv or runs"):
        dustagg.read_results(tmp_path)
    with pytest.raises(ValueError, match="results.h5.*not an H5MD file"):
        dustagg.read_trajectory(aggregate_sweep / "results.h5")
    assert math.isfinite(dustagg.read_sweep(aggregate_sweep).fits.epsilon[0].a_per_m_s)


def test_a_passivation_series_ends_when_its_target_is_destroyed(aggregate_sweep):
    # At 40 m/s, two 8-monomer projectiles can shatter the 200-monomer target: no body is left for the
    # second barrage, so such a run has one row (its target all eroded) where the others have two.
    table = dustagg.read_results(aggregate_sweep)
    first = table.select(barrage=1.0)
    destroyed = set(first.where(first["n_body"] == 0.0)["run"])
    assert destroyed, "the figures sweep should destroy a target"
    for run in set(table["run"]):
        assert table.select(run=run).rows == (1 if run in destroyed else 2), run
