"""dustagg erode --slurm on a real one-node Slurm started for these tests (local_slurm.py): the array and
its collect job give the --jobs 1 table; a task cancelled in the middle is redone by submitting again,
every run finishing exactly once; a task that fails is named by --status with its error while the
others finish; a submission while tasks are queued is refused. Skipped where Slurm is not installed."""
import json
import os
import re
import shutil
import subprocess
import time

import pytest

from local_slurm import LocalSlurm, missing_programs
from sweep_copies import copy_sweep, table

pytestmark = pytest.mark.skipif(bool(missing_programs()),
                                reason=f"Slurm is not installed (no {', '.join(missing_programs())}; apt-get install slurm-wlm munge)")


@pytest.fixture(scope="module")
def slurm(tmp_path_factory):
    cluster = LocalSlurm(tmp_path_factory.mktemp("slurm"))
    try:
        cluster.start()
        yield cluster
    finally:
        cluster.stop()


def erode(exe, slurm, *args, cwd, check=True):
    done = subprocess.run([exe, "erode", *map(str, args)], cwd=cwd, env=slurm.env, capture_output=True, text=True)
    if check and done.returncode != 0:
        raise AssertionError(f"dustagg erode {' '.join(map(str, args))} failed ({done.returncode}): {done.stderr}")
    return done


def submitted(stdout: str) -> list:
    """The job ids `--submit` printed: array job (if any) and collect job."""
    m = re.search(r"submitted: array job (\S+) \(\d+ tasks\), collect job (\S+)", stdout)
    assert m, stdout
    return [j for j in m.groups() if j != "none"]


def tasks(slurm, job: str) -> dict:
    """{task id: state} of an array job while squeue knows it."""
    q = slurm.run("squeue", "--noheader", "--array", "--format=%i %T", f"--jobs={job}", check=False)
    return dict(line.split() for line in q.stdout.splitlines() if line.strip())


@pytest.fixture(scope="module")
def serial(dustagg_exe, tmp_path_factory):
    where = tmp_path_factory.mktemp("serial")
    sweep = copy_sweep(dustagg_exe, where)
    subprocess.run([dustagg_exe, "erode", sweep, "--backend", "reference", "--output", "one"], cwd=where, check=True, capture_output=True)
    return where / "one"


def test_the_array_and_its_collect_job_give_the_serial_table(dustagg_exe, slurm, serial, tmp_path):
    sweep = copy_sweep(dustagg_exe, tmp_path)
    done = erode(dustagg_exe, slurm, sweep, "--backend", "reference", "--output", "out", "--slurm", "--submit",
                 "--time-limit", "00:10:00", cwd=tmp_path)
    jobs = submitted(done.stdout)
    assert len(jobs) == 2
    script = (tmp_path / ".out.partial" / "slurm" / "array.sbatch").read_text()
    assert "#SBATCH --array=0-5\n" in script and "#SBATCH --time=00:10:00\n" in script
    slurm.wait_for_jobs(jobs)
    out = tmp_path / "out"
    assert (out / "results.csv").exists(), erode(dustagg_exe, slurm, "--status", "out", cwd=tmp_path).stdout
    assert table(out) == table(serial)  # row for row, every column but the wall time
    assert len(list((out / "slurm" / "logs").glob("array-*.out"))) == 6
    # Collecting again (a collect job run twice) changes nothing.
    again = erode(dustagg_exe, slurm, "--collect", "out", cwd=tmp_path)
    assert "complete already" in again.stdout and table(out) == table(serial)
    assert (out / "figures").is_dir() or "figures were not made" in next((out / "slurm" / "logs").glob("collect-*.out")).read_text()


def test_a_cancelled_task_is_redone_once_by_submitting_again(dustagg_exe, slurm, tmp_path):
    sweep = copy_sweep(dustagg_exe, tmp_path, run_s=2e-6)
    done = erode(dustagg_exe, slurm, sweep, "--backend", "reference", "--output", "out", "--slurm", "--submit",
                 "--max-parallel", "1", cwd=tmp_path)
    array, collect = submitted(done.stdout)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and tasks(slurm, array).get(f"{array}_0") != "RUNNING":
        time.sleep(0.05)
    # The first task, in the middle of its run (it lasts seconds; the claim is made at its start).
    staging = tmp_path / ".out.partial"
    while time.monotonic() < deadline and not (staging / "launches" / "0.running.json").exists():
        time.sleep(0.05)
    assert re.search(r"#SBATCH --time=\d+-\d\d:\d\d:00\n", (staging / "slurm" / "array.sbatch").read_text())  # auto
    # Submitting the same sweep file again while its tasks are queued or running: refused, naming them.
    refused = erode(dustagg_exe, slurm, sweep, "--output", "out", "--slurm", "--submit", cwd=tmp_path, check=False)
    assert refused.returncode == 1 and f"still queued or running in Slurm (jobs {array}" in refused.stderr, refused.stderr
    # Another sweep on the same directory: refused as without Slurm.
    other = tmp_path / "other.toml"
    other.write_text(sweep.read_text().replace("velocities_m_s = [3.0, 10.0, 40.0]", "velocities_m_s = [5.0]"))
    refused = erode(dustagg_exe, slurm, other, "--output", "out", "--slurm", cwd=tmp_path, check=False)
    assert refused.returncode == 1 and "an interrupted run of 'out' exists" in refused.stderr, refused.stderr
    slurm.run("scancel", f"{array}_0")
    slurm.wait_for_jobs([array, collect])
    assert not (tmp_path / "out").exists()  # the collect job found a run missing and left the sweep unfinished
    status = erode(dustagg_exe, slurm, "--status", "out", cwd=tmp_path).stdout
    assert "5 of 6 runs done" in status and "launch 0 interrupted" in status, status
    before = {p.name: p.stat().st_mtime_ns for p in staging.glob("runs/*.json")}
    again = erode(dustagg_exe, slurm, "--resume", "out", "--slurm", "--submit", cwd=tmp_path)
    assert "array job" in again.stdout and "(1 tasks)" in again.stdout, again.stdout
    assert "#SBATCH --array=0\n" in (staging / "slurm" / "array.sbatch").read_text()
    slurm.wait_for_jobs(submitted(again.stdout))
    out = tmp_path / "out"
    rows = table(out)
    assert sorted(r["run"] for r in rows) == sorted(json.loads((out / "launches.json").read_text())["launches"][k][0] for k in range(6))
    assert len({r["run"] for r in rows}) == len(rows) == 6  # none lost, none twice
    assert {p.name: p.stat().st_mtime_ns for p in out.glob("runs/*.json") if p.name in before} == before  # not redone


def test_a_failed_task_is_named_by_status_while_the_others_finish(dustagg_exe, slurm, tmp_path):
    sweep = copy_sweep(dustagg_exe, tmp_path)
    erode(dustagg_exe, slurm, sweep, "--backend", "reference", "--output", "out", "--slurm", cwd=tmp_path)
    (tmp_path / "target.h5").unlink()  # the launches on target 'from_file' (3 to 5) cannot read it
    done = erode(dustagg_exe, slurm, "--resume", "out", "--slurm", "--submit", cwd=tmp_path, check=False)
    assert done.returncode == 1 and "target.h5" in done.stderr  # a resumed sweep still checks its targets
    # Submitted as written (the scripts are the user's to sbatch too).
    staging = tmp_path / ".out.partial"
    array = slurm.run("sbatch", "--parsable", staging / "slurm" / "array.sbatch").stdout.strip()
    slurm.wait_for_jobs([array])
    status = erode(dustagg_exe, slurm, "--status", "out", cwd=tmp_path).stdout
    assert "3 of 6 runs done" in status and "3 failed" in status, status
    for launch in (3, 4, 5):
        line = next(l for l in status.splitlines() if l.strip().startswith(f"launch {launch} failed"))
        assert f"Slurm job {array}_{launch}" in line and "target.h5" in line, line


def test_slurm_without_sbatch_is_refused(dustagg_exe, tmp_path):
    sweep = copy_sweep(dustagg_exe, tmp_path)
    env = dict(os.environ, PATH="/nonexistent")
    done = subprocess.run([dustagg_exe, "erode", sweep, "--output", "out", "--slurm"], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert done.returncode == 1 and "sbatch" in done.stderr and "not on PATH" in done.stderr, done.stderr
    assert not list(tmp_path.glob("*out*"))
