"""The tables of bench/gpu_check.sh: python3 gpu_check_summary.py OUTPUT_DIR.

Reads what the check wrote into OUTPUT_DIR (machine.txt, steps.txt, equivalence.json and the benchmarks'
JSON) and writes summary.json and summary.md there. Standard library only: a bare GPU machine has
python3 but none of our packages. Exits 1 when a step failed or a test did not pass.
"""
from __future__ import annotations

import csv
import json
import re
import sys
from pathlib import Path

PAPER_RUN_S = 120e-6  # the paper's calibration run length (physics.md §7.1)
H100_HBM_BYTES_S = 3.35e12  # the memory roofline docs/kernels.md's performance model uses


def read_key_values(path: Path) -> dict:
    out = {}
    if path.exists():
        for line in path.read_text().splitlines():
            key, _, value = line.partition("=")
            if key:
                out[key.strip()] = value.strip()
    return out


def read_steps(path: Path) -> dict:
    steps = {}
    if path.exists():
        for line in path.read_text().splitlines():
            match = re.match(r"(\S+) rc=(\d+) seconds=(\d+)", line)
            if match:
                steps[match.group(1)] = {"exit": int(match.group(2)), "seconds": int(match.group(3))}
    return steps


def read_tests(path: Path) -> dict:
    if not path.exists():
        return {"ran": 0, "failed": 0, "failures": ["no test report (the test program did not finish)"]}
    report = json.loads(path.read_text())
    failures = [f"{suite['name']}.{case['name']}" for suite in report.get("testsuites", []) for case in suite.get("testsuite", [])
                if case.get("failures")]
    return {"ran": report.get("tests", 0), "failed": len(failures), "skipped": report.get("disabled", 0), "failures": failures}


def read_benchmarks(path: Path) -> list:
    if not path.exists():
        return []
    rows = []
    for b in json.loads(path.read_text()).get("benchmarks", []):
        if b.get("run_type", "iteration") != "iteration":
            continue
        # Rates per wall-clock second, from the real time: the benchmark's own rate counters divide by
        # CPU time, and a GPU backend's host thread sleeps in the fence.
        unit = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[b.get("time_unit", "ns")]
        seconds = b["real_time"] * unit
        rate = lambda key: b[key] / seconds if b.get(key) is not None and seconds > 0 else None
        rows.append({
            "name": b["name"],
            "seconds_per_step": seconds,
            "particles": b.get("particles"),
            "contacts": b.get("contacts"),
            "members": b.get("members"),
            "particle_steps_per_s": rate("particles"),
            "contact_updates_per_s": rate("contacts"),
            "member_steps_per_s": rate("members"),
            "error": b.get("error_message") if b.get("error_occurred") else None,
        })
    return rows


def read_kernel_times(path: Path, most: int = 12) -> list:
    """The kernel timer's rows (bench/kernel_times.cpp) for the launch, largest first: the kernels'
    share of the time they took together, and microseconds per call. The views' initialisations (the
    set-up's, not the step's) are left out."""
    if not path.exists():
        return []
    with path.open(newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["kind"] == "kernel" and not r["name"].startswith("Kokkos::View::initialization")]
    total = sum(float(r["seconds"]) for r in rows)
    rows.sort(key=lambda r: -float(r["seconds"]))
    return [{"kernel": r["name"], "calls": int(r["calls"]), "seconds": float(r["seconds"]),
             "share": float(r["seconds"]) / total if total > 0 else None,
             "us_per_call": 1e6 * float(r["seconds"]) / int(r["calls"])} for r in rows[:most]]


def dt_default_s(info: Path) -> float:
    match = re.search(r"dt_default_s\s+(\S+)", info.read_text()) if info.exists() else None
    return float(match.group(1)) if match else float("nan")


def number(value, digits=3) -> str:
    return "—" if value is None else f"{value:.{digits}g}"


def main(directory: str) -> int:
    out = Path(directory)
    machine = read_key_values(out / "machine.txt")
    steps = read_steps(out / "steps.txt")
    tests = read_tests(out / "equivalence.json")
    kernels = read_benchmarks(out / "kernels.json")
    ensembles = read_benchmarks(out / "ensembles.json")
    launch_and_check = read_benchmarks(out / "erosion_launch.json")
    launch = [r for r in launch_and_check if r["name"].startswith("erosion_launch/")]
    checks = [r for r in launch_and_check if r["name"].startswith(("erosion_check/", "erosion_state/"))]
    launch_kernels = read_kernel_times(out / "launch_kernels.csv")
    dt = dt_default_s(out / "info.txt")
    for row in launch:
        row["steps_per_s"] = 1.0 / row["seconds_per_step"]
        row["paper_run_hours"] = PAPER_RUN_S / dt * row["seconds_per_step"] / 3600.0
    step_by_size = {r["name"].rsplit("/", 1)[-1]: r["seconds_per_step"] for r in launch}
    for row in checks:
        step = step_by_size.get(row["name"].rsplit("/", 1)[-1])
        row["steps_per_check"] = row["seconds_per_step"] / step if step else None
    summary = {"machine": machine, "steps": steps, "tests": tests, "kernels": kernels, "ensembles": ensembles,
               "erosion_launch": launch, "erosion_check": checks, "launch_kernels": launch_kernels, "dt_s": dt}
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")

    md = [f"# GPU check: {machine.get('backend', '?')}, {machine.get('gpu', machine.get('cpu', '?'))}", "",
          f"{machine.get('date_utc', '?')}, commit {machine.get('commit', '?')}{' (quick)' if machine.get('quick') == '1' else ''}.", "",
          "| step | exit | seconds |", "|---|---|---|"]
    md += [f"| {name} | {s['exit']} | {s['seconds']} |" for name, s in steps.items()]
    md += ["", f"Tests against the reference: {tests['ran']} ran, {tests['failed']} failed."]
    md += [f"* FAILED {name}" for name in tests["failures"]]
    md += ["", "| kernel benchmark | ms per call | particles | contacts | particle-steps/s | contact-updates/s |", "|---|---|---|---|---|---|"]
    md += [f"| {r['name']} | {number(1e3 * r['seconds_per_step'])} | {number(r['particles'])} | {number(r['contacts'])} | "
           f"{number(r['particle_steps_per_s'])} | {number(r['contact_updates_per_s'])} |" for r in kernels]
    md += ["", "| members (1e4 PCA each) | ms per step | member-steps/s | particle-steps/s |", "|---|---|---|---|"]
    md += [f"| {r['name'].rsplit('/', 1)[-1]} | {number(1e3 * r['seconds_per_step'])} | {number(r['member_steps_per_s'])} | "
           f"{number(r['particle_steps_per_s'])} |" for r in ensembles]
    md += ["", "| erosion launch | steps/s | particle-steps/s | hours for 120 µs |", "|---|---|---|---|"]
    md += [f"| {r['name']} | {number(r['steps_per_s'])} | {number(r['particle_steps_per_s'])} | {number(r['paper_run_hours'])} |"
           for r in launch]
    md += ["", "| erosion check's read (check), whole state (state) | ms per read | cost in steps of the launch |", "|---|---|---|"]
    md += [f"| {r['name']} | {number(1e3 * r['seconds_per_step'])} | {number(r.get('steps_per_check'))} |" for r in checks]
    if launch_kernels:
        md += ["", "| the launch's kernels (fenced one by one) | calls | µs per call | share of the kernels' time |", "|---|---|---|---|"]
        md += [f"| {r['kernel']} | {r['calls']} | {number(r['us_per_call'])} | {number(100 * r['share'], 2)} % |" for r in launch_kernels]
    md += ["", f"Memory roofline of the performance model (docs/kernels.md): {H100_HBM_BYTES_S:.3g} B/s on an H100."]
    (out / "summary.md").write_text("\n".join(md) + "\n")
    print("\n".join(md))
    failed = any(s["exit"] != 0 for s in steps.values()) or tests["failed"] > 0 or tests["ran"] == 0
    failed = failed or any(r["error"] for r in kernels + ensembles + launch_and_check) or not (kernels and ensembles and launch and checks)
    return 1 if failed else 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print("usage: gpu_check_summary.py OUTPUT_DIR", file=sys.stderr)
        sys.exit(2)
    sys.exit(main(sys.argv[1]))
