"""Fixtures for the Python package's tests: real outputs, written in the test session by the dustagg
program under test (DUSTAGG_EXE, set by ctest), in a temporary directory removed afterwards."""
import os
import shutil
import subprocess
from pathlib import Path

import pytest

DATA = Path(__file__).resolve().parent.parent / "data"


@pytest.fixture(scope="session")
def dustagg_exe() -> str:
    exe = os.environ.get("DUSTAGG_EXE")
    if not exe or not Path(exe).is_file():
        pytest.fail("DUSTAGG_EXE must name the dustagg program (ctest sets it)")
    return exe


def run_dustagg(exe: str, *args, cwd=None, env=None) -> subprocess.CompletedProcess:
    done = subprocess.run([exe, *map(str, args)], cwd=cwd, env=env, capture_output=True, text=True)
    if done.returncode != 0:
        raise AssertionError(f"dustagg {' '.join(map(str, args))} failed ({done.returncode}): {done.stderr}")
    return done


@pytest.fixture(scope="session")
def outputs(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("dustagg-outputs")


@pytest.fixture(scope="session")
def aggregate_sweep(dustagg_exe, outputs) -> Path:
    """Free-aggregate sweep with several velocities, seeds, projectile sizes and two barrages (2 s)."""
    out = outputs / "aggregate"
    run_dustagg(dustagg_exe, "erode", DATA / "sweeps" / "figures_aggregate.toml", "--backend", "kokkos-serial", "--output", out)
    return out


@pytest.fixture(scope="session")
def cake_sweep(dustagg_exe, outputs) -> Path:
    out = outputs / "cake"
    run_dustagg(dustagg_exe, "erode", DATA / "sweeps" / "figures_cake.toml", "--backend", "kokkos-serial", "--output", out)
    return out


@pytest.fixture(scope="session")
def cake_run(dustagg_exe, outputs) -> Path:
    """dustagg run of the example cake bombardment, shortened: projectiles in flight and hitting."""
    out = outputs / "run"
    scene = DATA.parent.parent / "examples" / "cake_bombardment.toml"
    run_dustagg(dustagg_exe, "run", scene, "--set", "run.steps=300", "--set", "run.output_every=100",
                "--set", "sample.n=400", "--set", "sample.base_um=[8, 8]", "--backend", "kokkos-serial", "--output", out)
    return out


@pytest.fixture(scope="session")
def pair_run(dustagg_exe, outputs) -> Path:
    out = outputs / "pair"
    run_dustagg(dustagg_exe, "pair", "--speed", "5", "--offset", "0.3", "--output-every", "1000", "--output", out)
    return out


@pytest.fixture(scope="session")
def sample_file(dustagg_exe, outputs) -> Path:
    out = outputs / "bam2.h5"
    run_dustagg(dustagg_exe, "generate", "bam2", "--n", "300", "--seed", "4", "--output", out)
    return out


@pytest.fixture()
def copy_of(tmp_path):
    """A copy of an output directory that a test may change."""
    def copy(directory: Path) -> Path:
        return Path(shutil.copytree(directory, tmp_path / directory.name))
    return copy
