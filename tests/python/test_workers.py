"""dustagg erode --jobs N: local worker processes give the table of --jobs 1; a worker killed leaves its
launch to --resume, which redoes only that; Ctrl-C stops every worker and leaves a directory that resumes;
bad values of --jobs and --task are refused; --interim gives the tables of the runs finished so far."""
import json
import os
import re
import signal
import subprocess
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from sweep_copies import copy_sweep, table


def erode(exe, *args, cwd, check=True):
    done = subprocess.run([exe, "erode", *map(str, args)], cwd=cwd, capture_output=True, text=True)
    if check and done.returncode != 0:
        raise AssertionError(f"dustagg erode {' '.join(map(str, args))} failed ({done.returncode}): {done.stderr}")
    return done


@pytest.fixture(scope="module")
def serial(dustagg_exe, tmp_path_factory):
    where = tmp_path_factory.mktemp("serial")
    sweep = copy_sweep(dustagg_exe, where)
    erode(dustagg_exe, sweep, "--backend", "kokkos-serial", "--output", "one", cwd=where)
    return where / "one"


def test_two_workers_give_the_table_of_one(dustagg_exe, serial, tmp_path):
    sweep = copy_sweep(dustagg_exe, tmp_path)
    done = erode(dustagg_exe, sweep, "--backend", "kokkos-serial", "--output", "two", "--jobs", "2", cwd=tmp_path)
    two = tmp_path / "two"
    assert table(two) == table(serial)
    assert json.loads((two / "fits.json").read_text()) == json.loads((serial / "fits.json").read_text())
    with h5py.File(two / "results.h5") as a, h5py.File(serial / "results.h5") as b:
        columns = [name for name in b["results"] if name != "wall_time_s"]
        assert sorted(a["results"]) == sorted(b["results"])
        for name in columns:
            assert np.array_equal(a["results"][name][()], b["results"][name][()]), name
    # Each launch was run by a worker of its own, which logged it.
    logs = sorted((two / "launches").glob("*.log"))
    assert len(logs) == 6 and all("dustagg erode: launch" in log.read_text() for log in logs)
    assert "launch 5 finished" in done.stderr


def running_launches(staging: Path) -> list:
    return [json.loads(p.read_text()) for p in staging.glob("launches/*.running.json")]


def wait_until(condition, timeout_s=60.0, what="a condition"):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        time.sleep(0.05)
    raise TimeoutError(f"waited {timeout_s} s for {what}")


def alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def test_a_killed_worker_leaves_its_launch_to_resume(dustagg_exe, tmp_path):
    sweep = copy_sweep(dustagg_exe, tmp_path, run_s=2e-6)
    pool = subprocess.Popen([dustagg_exe, "erode", sweep, "--backend", "reference", "--output", "out", "--jobs", "2",
                             "--progress-every", "0.5"], cwd=tmp_path, stderr=subprocess.PIPE, text=True)
    staging = tmp_path / ".out.partial"
    victim = wait_until(lambda: running_launches(staging), what="a running launch")[0]
    os.kill(victim["pid"], signal.SIGKILL)
    _, err = pool.communicate(timeout=300)
    assert pool.returncode == 1, err
    assert "killed by signal 9" in err and "did not finish" in err
    # Progress: a total (done, running, pending, elapsed) and a line per worker with how far its launch is.
    assert re.search(r"^dustagg erode: \d done, \d running, \d pending of 6 runs; elapsed 0m\d\ds", err, re.M), err
    assert re.search(r"^  worker [12]: launch \d \(\S+\): [0-9.e+-]+ of at most 2 us simulated, [0-9.e+]+ steps/s$", err, re.M), err
    status = subprocess.run([dustagg_exe, "erode", "--status", "out"], cwd=tmp_path, capture_output=True, text=True, check=True)
    assert "5 of 6 runs done" in status.stdout and "interrupted" in status.stdout, status.stdout
    finished = {p.name: p.stat().st_mtime_ns for p in staging.glob("runs/*.json")}
    assert len(finished) == 5
    erode(dustagg_exe, "--resume", "out", "--jobs", "2", cwd=tmp_path)
    out = tmp_path / "out"
    assert sorted(row["run"] for row in table(out)) == sorted(p.stem for p in out.glob("runs/*.json"))
    assert len(table(out)) == 6
    assert {p.name: p.stat().st_mtime_ns for p in out.glob("runs/*.json") if p.name in finished} == finished  # not redone


def test_ctrl_c_stops_every_worker_and_the_sweep_resumes(dustagg_exe, serial, tmp_path):
    sweep = copy_sweep(dustagg_exe, tmp_path, run_s=2e-6)
    pool = subprocess.Popen([dustagg_exe, "erode", sweep, "--backend", "reference", "--output", "out", "--jobs", "2"],
                            cwd=tmp_path, stderr=subprocess.PIPE, text=True, start_new_session=True)
    staging = tmp_path / ".out.partial"
    workers = wait_until(lambda: len(running_launches(staging)) == 2 and running_launches(staging), what="two running launches")
    os.killpg(pool.pid, signal.SIGINT)  # what a terminal's Ctrl-C does: the whole foreground group
    _, err = pool.communicate(timeout=60)
    assert pool.returncode == 130, err
    assert "continue with --resume out" in err
    for w in workers:
        wait_until(lambda: not alive(w["pid"]), timeout_s=10, what=f"worker {w['pid']} to stop")
    assert not (tmp_path / "out").exists() and (staging / ".resumable").exists()
    erode(dustagg_exe, "--resume", "out", "--jobs", "2", cwd=tmp_path)
    assert len(table(tmp_path / "out")) == 6


@pytest.mark.parametrize("args, message", [
    (["--jobs", "0"], "--jobs 0: give a whole number of at least 1, or auto"),
    (["--jobs", "-2"], "--jobs -2: give a whole number of at least 1, or auto"),
    (["--jobs", "two"], "--jobs two: give a whole number of at least 1, or auto"),
])
def test_bad_job_counts_are_refused(dustagg_exe, tmp_path, args, message):
    sweep = copy_sweep(dustagg_exe, tmp_path)
    done = erode(dustagg_exe, sweep, "--output", "out", *args, cwd=tmp_path, check=False)
    assert done.returncode == 1 and message in done.stderr, done.stderr
    assert not list(tmp_path.glob("*out*"))


def test_a_task_out_of_range_is_refused_with_the_range(dustagg_exe, tmp_path):
    sweep = copy_sweep(dustagg_exe, tmp_path)
    erode(dustagg_exe, sweep, "--backend", "kokkos-serial", "--output", "out", "--stop-after-runs", "1", cwd=tmp_path, check=False)
    done = erode(dustagg_exe, "--output", "out", "--task", "6", cwd=tmp_path, check=False)
    assert done.returncode == 1 and "--task 6 is not a launch of this sweep (launches 0 to 5)" in done.stderr, done.stderr


def test_the_dry_run_bounds_each_run_by_the_steps_it_takes_at_most(dustagg_exe, tmp_path):
    sweep = copy_sweep(dustagg_exe, tmp_path, run_s=4e-7)  # every run lasts its maximum duration
    dry = subprocess.run([dustagg_exe, "erode", sweep, "--backend", "kokkos-serial", "--dry-run"], cwd=tmp_path,
                         capture_output=True, text=True, check=True).stdout
    bound = {m.group(1): int(m.group(2)) for m in re.finditer(r"^  (\S+): at most (\d+) steps, at most \S+ s$", dry, re.M)}
    assert len(bound) == 6 and re.search(r"^at most \S+ core-hours on kokkos-serial", dry, re.M), dry
    erode(dustagg_exe, sweep, "--backend", "kokkos-serial", "--output", "out", cwd=tmp_path)
    rows = table(tmp_path / "out")
    assert all(row["ended_by"] == "max_duration" for row in rows)
    assert {row["run"]: int(row["steps"]) for row in rows} == bound


def test_interim_tables_of_an_unfinished_sweep_are_its_finished_rows(dustagg_exe, serial, tmp_path):
    # Two of the six runs done (as if interrupted): --interim writes their rows, as the finished sweep has
    # them, and the fits of those rows, in a directory the readers take for a sweep's; the sweep itself is
    # untouched and still resumes.
    sweep = copy_sweep(dustagg_exe, tmp_path)
    erode(dustagg_exe, sweep, "--backend", "kokkos-serial", "--output", "out", "--stop-after-runs", "2", cwd=tmp_path, check=False)
    done = erode(dustagg_exe, "--interim", "out/", cwd=tmp_path)
    interim = tmp_path / "out-interim"
    assert "2 of its 6 runs" in done.stdout, done.stdout
    finished = table(serial)
    assert table(interim) == finished[:2]
    info = json.loads((interim / "interim.json").read_text())
    assert (info["runs_finished"], info["runs"]) == (2, 6)
    from dustagg.readers import read_sweep
    assert read_sweep(interim).results.rows == 2
    # Asked again: the directory exists (refused), then replaced with --overwrite.
    again = erode(dustagg_exe, "--interim", "out", cwd=tmp_path, check=False)
    assert again.returncode == 1 and "out-interim" in again.stderr, again.stderr
    erode(dustagg_exe, "--interim", "out", "--overwrite", cwd=tmp_path)
    erode(dustagg_exe, "--resume", "out", cwd=tmp_path)
    assert table(tmp_path / "out") == finished
    # A finished sweep has its own tables; a directory that is no sweep is named.
    done = erode(dustagg_exe, "--interim", "out", "--overwrite", cwd=tmp_path, check=False)
    assert done.returncode == 1 and "'out' has finished" in done.stderr, done.stderr
    done = erode(dustagg_exe, "--interim", "nothing", cwd=tmp_path, check=False)
    assert done.returncode == 1 and "not an unfinished sweep" in done.stderr and not (tmp_path / "nothing-interim").exists()
