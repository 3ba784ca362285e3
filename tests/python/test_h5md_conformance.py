"""Every H5MD file dustagg writes (trajectories of run and pair, samples, the before/after samples of a
sweep) follows the H5MD 1.1 specification's rules, checked here with h5py; counts and seeds are integers."""
import json

import h5py
import numpy as np
import pytest



def is_string(value):
    return isinstance(value, (str, bytes)) or (isinstance(value, np.ndarray) and value.dtype.kind in "SUO")


def check_time_series(group, frames=None):
    """An H5MD time-dependent element: step (integer, increasing), time (real, optional), value [frames, ...]."""
    assert {"step", "value"} <= set(group), group.name
    step, value = group["step"], group["value"]
    assert step.dtype.kind == "i" and step.ndim == 1, group.name
    assert np.all(np.diff(step[()]) > 0), f"{group.name}: steps not increasing"
    assert value.shape[0] == step.shape[0], group.name
    if "time" in group:
        assert group["time"].dtype.kind == "f" and group["time"].shape == step.shape, group.name
        assert is_string(group["time"].attrs.get("unit", "s")), group.name
    if frames is not None:
        assert step.shape[0] == frames, group.name
    for key in ("unit",):
        if key in value.attrs:
            assert is_string(value.attrs[key]), f"{group.name}/value: unit must be a string"
    return step.shape[0]


def check_h5md_file(path, integer_parameters):
    with h5py.File(path, "r") as f:
        version = f["h5md"].attrs["version"]
        assert version.dtype.kind == "i" and version.tolist() == [1, 1]
        assert is_string(f["h5md/creator"].attrs["name"]) and is_string(f["h5md/creator"].attrs["version"])
        assert is_string(f["h5md/author"].attrs["name"])
        for name, group in f["particles"].items():
            box = group["box"]
            dimension = box.attrs["dimension"]
            assert np.ndim(dimension) == 0 and np.asarray(dimension).dtype.kind == "i", "box/dimension: a scalar integer"
            boundary = box.attrs["boundary"]
            assert np.ndim(boundary) == 1 and len(boundary) == int(dimension), "box/boundary: one string per dimension"
            assert {b.decode() if isinstance(b, bytes) else b for b in boundary} <= {"periodic", "none"}
            particles = None
            for element in ("position", "velocity", "angular_velocity", "orientation"):
                frames = check_time_series(group[element])
                value = group[element]["value"]
                particles = value.shape[1] if particles is None else particles
                assert value.shape[1] == particles, f"{element}: particle count differs"
                if element in ("position", "velocity"):
                    assert value.shape[2] == int(dimension)
        for channel in f["observables/energy"].values():
            assert check_time_series(channel) == frames
        for key in integer_parameters:
            value = f["parameters"].attrs[key]
            assert np.ndim(value) == 0 and np.asarray(value).dtype.kind == "i", f"parameters/{key} must be an integer"
        for key, value in f["parameters"].attrs.items():
            assert np.ndim(value) == 0 or is_string(value), f"parameters/{key}: a scalar, not an array of one"


def test_run_trajectory(cake_run):
    check_h5md_file(cake_run / "trajectory.h5", ["seed", "projectile_seed", "steps", "output_every", "walls"])


def test_pair_trajectory(pair_run):
    check_h5md_file(pair_run / "trajectory.h5", ["rolling", "sliding", "twisting"])


def test_sample(sample_file):
    check_h5md_file(sample_file, ["seed", "n_requested"])


def test_sweep_samples_and_tables(cake_sweep):
    for sample in sorted((cake_sweep / "runs").glob("*.h5")):
        check_h5md_file(sample, ["seed"])
    with h5py.File(cake_sweep / "results.h5") as f:
        for column in ("seed", "steps", "barrage", "n_target", "n_body", "projectiles", "projectile_size"):
            assert f["results"][column].dtype.kind == "i", column
        assert f["results/epsilon"].dtype.kind == "f"
    for run in (cake_sweep / "runs").glob("*.json"):
        with open(run) as f:
            content = json.load(f)
        assert isinstance(content, dict) and all(isinstance(row, dict) for row in content["rows"]), run


def test_an_old_style_box_would_fail(tmp_path):
    # The check can fail: a box written as dustagg wrote it before (dimension as an array, one boundary string).
    path = tmp_path / "old.h5"
    with h5py.File(path, "w") as f:
        f.create_group("h5md").attrs["version"] = np.array([1, 1], dtype=np.int32)
        f["h5md"].create_group("creator").attrs.update(name="x", version="1")
        f["h5md"].create_group("author").attrs["name"] = "x"
        box = f.create_group("particles/all/box")
        box.attrs["dimension"] = np.array([3], dtype=np.int32)
        box.attrs["boundary"] = "none"
    with pytest.raises(AssertionError, match="box/dimension"):
        check_h5md_file(path, [])
