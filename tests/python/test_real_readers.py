"""dustagg's files opened by the readers people use: meshio for the XDMF sidecars of a trajectory (as
ParaView reads it) and ASE for the extended XYZ export, each compared value for value with the H5MD file."""
import h5py
import meshio
import numpy as np
import pytest
from ase import io as ase_io

from conftest import run_dustagg


def test_meshio_reads_every_frame_of_the_xdmf(cake_run):
    with h5py.File(cake_run / "trajectory.h5") as f:
        position = f["particles/all/position/value"][()]
        velocity = f["particles/all/velocity/value"][()]
        time = f["particles/all/position/time"][()]
        radius = float(f["parameters"].attrs["radius_m"])
    with meshio.xdmf.TimeSeriesReader(cake_run / "trajectory.xdmf") as reader:
        points, cells = reader.read_points_cells()
        assert reader.num_steps == len(time) == 4
        np.testing.assert_array_equal(points, position[0])
        assert cells[0].type == "vertex" and len(cells[0].data) == position.shape[1]
        for k in range(reader.num_steps):
            t, point_data, _ = reader.read_data(k)
            assert t == time[k]
            np.testing.assert_array_equal(point_data["position"], position[k])
            np.testing.assert_array_equal(point_data["velocity"], velocity[k])
            np.testing.assert_array_equal(point_data["radius"], np.full(position.shape[1], radius))
    assert not np.array_equal(position[0], position[-1])  # the frames are really different


def test_the_xdmf_views_copy_nothing(cake_run):
    # Each frame's arrays in /xdmf are virtual datasets over the H5MD series, not copies.
    with h5py.File(cake_run / "trajectory.h5") as f:
        view = f["xdmf/frame2/position"]
        assert view.is_virtual
        (source,) = view.virtual_sources()
        assert source.dset_name == "/particles/all/position/value"


@pytest.mark.parametrize("frame", [0, 2])
def test_ase_reads_the_extended_xyz_export(dustagg_exe, cake_run, tmp_path, frame):
    xyz = tmp_path / "frame.xyz"
    run_dustagg(dustagg_exe, "export", cake_run / "trajectory.h5", "--format", "xyz", "--frame", frame, "--output", xyz)
    atoms = ase_io.read(xyz, format="extxyz")
    with h5py.File(cake_run / "trajectory.h5") as f:
        position = f["particles/all/position/value"][frame]
        velocity = f["particles/all/velocity/value"][frame]
        time = f["particles/all/position/time"][frame]
        radius = float(f["parameters"].attrs["radius_m"])
    assert len(atoms) == len(position)
    np.testing.assert_array_equal(atoms.positions, position)  # 17 significant digits: the doubles round-trip
    np.testing.assert_array_equal(atoms.arrays["velo"], velocity)
    np.testing.assert_array_equal(atoms.arrays["radius"], np.full(len(position), radius))
    np.testing.assert_array_equal(atoms.arrays["id"], np.arange(len(position)))
    assert atoms.info["Time"] == time and atoms.info["time_units"] == "s"
    assert atoms.info["units"] == "m" and set(atoms.get_chemical_symbols()) == {"Si"}


def test_ase_reads_a_generated_sample(dustagg_exe, sample_file, tmp_path):
    xyz = tmp_path / "sample.xyz"
    run_dustagg(dustagg_exe, "export", sample_file, "--format", "xyz", "--output", xyz)
    atoms = ase_io.read(xyz, format="extxyz")
    with h5py.File(sample_file) as f:
        np.testing.assert_array_equal(atoms.positions, f["particles/all/position/value"][-1])
    assert atoms.info["kind"] == "bam2" and atoms.info["seed"] == 4
    assert set(atoms.arrays["fragment"]) == {0}  # a generated aggregate is one connected body


def test_meshio_reads_the_walls_of_a_cake_run(cake_run):
    # A lone cake sits in a box: the floor it rests on and four side walls as high as the cake.
    walls = meshio.read(cake_run / "walls.xdmf")
    with h5py.File(cake_run / "trajectory.h5") as f:
        floor_y = float(f["parameters"].attrs["floor_y_m"])
        n_walls = int(f["parameters"].attrs["walls"])
        first = f["particles/all/position/value"][0]
    (quads,) = walls.cells
    assert quads.type == "quad" and len(quads.data) == n_walls == 5
    corners = walls.points[quads.data]  # [wall, corner, xyz]
    (floor,) = [c for c in corners if np.allclose(c[:, 1], floor_y)]
    # The floor spans the particles (to within the 2 r margin); each side wall is vertical and bounds them.
    assert floor[:, 0].min() < first[:, 0].min() and floor[:, 0].max() > first[:, 0].max()
    sides = [c for c in corners if not np.allclose(c[:, 1], floor_y)]
    assert len(sides) == 4
    for c in sides:
        axis = 0 if np.ptp(c[:, 0]) < 1e-12 else 2  # constant x or constant z
        assert np.ptp(c[:, axis]) < 1e-12
