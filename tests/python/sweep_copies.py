"""The test sweep tests/data/sweeps/workers.toml copied into a test's directory with the target file it
reads, optionally with longer runs; and the results table of a sweep directory for comparisons."""
import csv
import re
import subprocess
from pathlib import Path

SWEEP = Path(__file__).resolve().parent.parent / "data" / "sweeps" / "workers.toml"


def copy_sweep(exe: str, where: Path, run_s: float = None) -> Path:
    """workers.toml and its target.h5 in `where`; run_s: every run lasts this long (simulated), the
    stopping rule's quiet time made longer than that so that it never ends a run sooner."""
    where.mkdir(parents=True, exist_ok=True)
    text = SWEEP.read_text()
    if run_s is not None:
        text = re.sub(r"max_duration_s = .*", f"max_duration_s = {run_s:g}", text)
        text = re.sub(r"quiet_time_s = .*", f"quiet_time_s = {2 * run_s:g}", text)
    (where / "workers.toml").write_text(text)
    subprocess.run([exe, "generate", "pca", "--n", "200", "--seed", "7", "--output", where / "target.h5"],
                   check=True, capture_output=True)
    return where / "workers.toml"


def table(directory: Path, drop=("wall_time_s",)) -> list:
    """results.csv as a list of rows (dicts) without the columns that measure wall time."""
    with open(directory / "results.csv", newline="") as f:
        return [{k: v for k, v in row.items() if k not in drop} for row in csv.DictReader(f)]
