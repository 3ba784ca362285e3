"""A run interrupted and resumed reports what the uninterrupted run reports, to the bit: every energy
channel of every frame (read with h5py from the H5MD observables), not only the positions. The cut lies
between two locality sorts (every 50 steps), where the saved engine stores its particles in Morton order:
a resumed engine that started again in the original order would sum its energies in another order and
differ in the last bits (it did, before checkpoints kept the storage order)."""
import json
import subprocess

import h5py
import numpy as np
import pytest

from conftest import DATA, run_dustagg

SCENE = DATA.parent.parent / "examples" / "cake_bombardment.toml"


def host_backends(exe):
    info = json.loads(subprocess.run([exe, "info", "--json"], capture_output=True, text=True, check=True).stdout)
    text = json.dumps(info)
    return ["reference"] + [b for b in ("kokkos-serial", "kokkos-openmp") if f'"{b}"' in text]


def observables(path):
    with h5py.File(path) as f:
        energy = {name: f["observables/energy"][name]["value"][()] for name in f["observables/energy"]}
        return energy, f["particles/all/position/value"][()], f["particles/all/velocity/value"][()]


def test_a_resumed_run_reports_the_energies_of_the_uninterrupted_one(dustagg_exe, tmp_path):
    for backend in host_backends(dustagg_exe):
        args = ["run", SCENE, "--set", "run.steps=130", "--set", "run.output_every=10", "--backend", backend]
        run_dustagg(dustagg_exe, *args, "--output", tmp_path / f"whole-{backend}")
        stopped = subprocess.run([dustagg_exe, *map(str, args), "--output", str(tmp_path / f"cut-{backend}"),
                                  "--checkpoint-every", "20", "--stop-after", "73"], capture_output=True, text=True)
        assert stopped.returncode == 3, stopped.stderr  # stopped at step 73; resumes from step 60 (sorted at 50)
        run_dustagg(dustagg_exe, "run", "--resume", tmp_path / f"cut-{backend}")
        whole_energy, whole_x, whole_v = observables(tmp_path / f"whole-{backend}" / "trajectory.h5")
        cut_energy, cut_x, cut_v = observables(tmp_path / f"cut-{backend}" / "trajectory.h5")
        assert sorted(cut_energy) == sorted(whole_energy)
        for name, values in whole_energy.items():
            assert np.array_equal(cut_energy[name], values), (backend, name, np.nonzero(cut_energy[name] != values))
        assert np.array_equal(cut_x, whole_x) and np.array_equal(cut_v, whole_v), backend
