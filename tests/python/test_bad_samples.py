"""Sample files are validated where they enter: a corrupted coordinate, two monomers in one place and a
radius that contradicts the material are refused with one line naming the file, and a refused run
leaves nothing behind (no output, no staging directory that would block or mislead the next run)."""
import shutil
import subprocess

import h5py
import pytest


def corrupted(sample_file, tmp_path, change):
    path = tmp_path / "sample.h5"
    shutil.copy(sample_file, path)
    with h5py.File(path, "r+") as f:
        change(f)
    return path


def move_monomer(index, to):
    def change(f):
        values = f["particles/all/position/value"]
        frame = values[-1]
        frame[index] = to(frame)
        values[-1] = frame
    return change


def set_radius(radius_m):
    def change(f):
        f["parameters"].attrs["radius_m"] = radius_m
    return change


def refused(dustagg_exe, *args, cwd):
    done = subprocess.run([dustagg_exe, *map(str, args)], capture_output=True, text=True, cwd=cwd, timeout=60)
    assert done.returncode == 1, done.stderr
    assert done.stderr.count("\n") == 1 and done.stderr.startswith("dustagg: error: "), done.stderr
    return done.stderr


def scene_for(sample, tmp_path):
    scene = tmp_path / "scene.toml"
    scene.write_text(f'name = "bad"\n[sample]\nfile = "{sample}"\n[run]\nsteps = 10\noutput_every = 5\n')
    return scene


@pytest.mark.parametrize("change, message", [
    (move_monomer(5, lambda frame: [1.8e127, 0.0, 0.0]), "beyond 1 m of the origin"),
    (move_monomer(5, lambda frame: frame[6]), "overlap by more than a radius"),
    (set_radius(0.5e-6), "was made for monomers of radius 5e-07 m; the material 'silicate' has 6e-07 m"),
])
def test_a_bad_sample_is_refused_by_run_and_leaves_nothing(dustagg_exe, sample_file, tmp_path, change, message):
    sample = corrupted(sample_file, tmp_path, change)
    error = refused(dustagg_exe, "run", scene_for(sample, tmp_path), "--output", "out", cwd=tmp_path)
    assert message in error and str(sample) in error
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sample.h5", "scene.toml"]  # no output, no .out.partial


def test_analyze_refuses_an_absurd_coordinate_at_once(dustagg_exe, sample_file, tmp_path):
    sample = corrupted(sample_file, tmp_path, move_monomer(0, lambda frame: [0.0, -1.8e127, 0.0]))
    assert "beyond 1 m of the origin" in refused(dustagg_exe, "analyze", sample, cwd=tmp_path)
