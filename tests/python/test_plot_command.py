"""`dustagg plot DIR` (the C++ tool calling the Python package) and `python3 -m dustagg.plot`, with the
choice of interpreter and the errors a user meets."""
import json
import os
import subprocess
import sys

import pytest

from conftest import run_dustagg

FORMATS = ("pdf", "svg", "png")


def test_plot_draws_every_figure_of_the_sweep_and_the_renders(dustagg_exe, aggregate_sweep, copy_of):
    sweep = copy_of(aggregate_sweep)
    out = run_dustagg(dustagg_exe, "plot", sweep).stdout
    names = {p.name for p in (sweep / "figures").iterdir()}
    for stem in ("epsilon_vs_velocity", "epsilon_vs_velocity_by_size", "crossover_vs_size", "passivation", "fragment_sizes"):
        assert {f"{stem}.{fmt}" for fmt in FORMATS} <= names, stem
    # Renders of each point's first seed: a before picture for each of the 12 points; an after picture
    # except where the barrages destroyed the target (nothing left to draw).
    befores = sorted(p for p in names if p.endswith(".before.png"))
    afters = sorted(p for p in names if p.endswith(".after.png"))
    assert len(befores) == 12 and 0 < len(afters) <= 12
    assert "5 figures (pdf, svg, png)" in out and "renders" in out
    assert not [p for p in names if p.startswith(".")]  # no staging file left behind


def test_plot_of_a_cake_sweep(dustagg_exe, cake_sweep, copy_of):
    sweep = copy_of(cake_sweep)
    run_dustagg(dustagg_exe, "plot", sweep)
    names = {p.name for p in (sweep / "figures").iterdir()}
    assert {f"epsilon_vs_velocity.{fmt}" for fmt in FORMATS} <= names
    assert "passivation.pdf" not in names and "crossover_vs_size.pdf" not in names  # one barrage, one size


def test_plot_sets_several_cake_sweeps_side_by_side_into_output(dustagg_exe, cake_sweep, copy_of, tmp_path):
    sweep = copy_of(cake_sweep)
    out = run_dustagg(dustagg_exe, "plot", cake_sweep, sweep, "--output", tmp_path / "both").stdout
    assert {f"epsilon_vs_cake_height.{fmt}" for fmt in FORMATS} == {p.name for p in (tmp_path / "both" / "figures").iterdir()}
    assert "1 figures" in out and not (sweep / "figures").exists()  # nothing drawn into the sweeps themselves
    for args, complaint in (([cake_sweep, sweep], "--output OUT"), ([sweep, "--output", tmp_path / "one"], "--output is for several")):
        done = subprocess.run([dustagg_exe, "plot", *map(str, args)], capture_output=True, text=True)
        assert done.returncode != 0 and complaint in done.stderr, done.stderr
    assert not (tmp_path / "one").exists()
    done = subprocess.run([dustagg_exe, "plot", cake_sweep, tmp_path / "missing", "--output", tmp_path / "two"],
                          capture_output=True, text=True)
    assert done.returncode != 0 and f"'{tmp_path / 'missing'}' does not exist" in done.stderr, done.stderr
    assert not (tmp_path / "two").exists()


def test_plot_refuses_a_directory_that_is_no_output(dustagg_exe, tmp_path):
    done = subprocess.run([dustagg_exe, "plot", tmp_path], capture_output=True, text=True)
    assert done.returncode != 0
    assert "is not the output of dustagg erode" in done.stderr and str(tmp_path) in done.stderr
    assert not (tmp_path / "figures").exists()


def test_plot_names_the_interpreter_that_lacks_the_modules(dustagg_exe, aggregate_sweep, copy_of, tmp_path):
    sweep = copy_of(aggregate_sweep)
    # An interpreter without the modules: a Python that ignores every installed package.
    bare = tmp_path / "bare-python"
    bare.write_text(f"#!/bin/sh\nexec {sys.executable} -I -S \"$@\"\n")
    bare.chmod(0o755)
    env = dict(os.environ, DUSTAGG_PYTHON=str(bare))
    done = subprocess.run([dustagg_exe, "plot", sweep], capture_output=True, text=True, env=env)
    assert done.returncode != 0
    assert f"{bare} (DUSTAGG_PYTHON)" in done.stderr or str(bare) in done.stderr
    assert "lacks numpy" in done.stderr and "apt-get install python3-numpy" in done.stderr
    assert not (sweep / "figures").exists()
    env["DUSTAGG_PYTHON"] = str(tmp_path / "no-such-python")
    done = subprocess.run([dustagg_exe, "plot", sweep], capture_output=True, text=True, env=env)
    assert done.returncode != 0 and "no-such-python (DUSTAGG_PYTHON) does not run" in done.stderr


def test_plot_skips_a_python_without_the_modules_first_on_path(dustagg_exe, aggregate_sweep, copy_of, tmp_path):
    # As with a pyenv or virtual environment first on PATH: its python3 lacks the modules, the next one has them.
    sweep = copy_of(aggregate_sweep)
    (tmp_path / "bin").mkdir()
    shim = tmp_path / "bin" / "python3"
    shim.write_text(f"#!/bin/sh\nexec {sys.executable} -I -S \"$@\"\n")
    shim.chmod(0o755)
    env = {k: v for k, v in os.environ.items() if k != "DUSTAGG_PYTHON"}
    env["PATH"] = f"{tmp_path / 'bin'}:{env['PATH']}"
    info = json.loads(run_dustagg(dustagg_exe, "info", "--json", env=env).stdout)["python"]
    if os.path.realpath(sys.executable) != os.path.realpath("/usr/bin/python3"):
        pytest.skip("the fallback is /usr/bin/python3, which is not the interpreter running these tests")
    assert info["chosen_by"] == "system" and info["interpreter"] == "/usr/bin/python3"
    run_dustagg(dustagg_exe, "plot", sweep, env=env)
    assert (sweep / "figures" / "epsilon_vs_velocity.pdf").is_file()


def test_python_module_refuses_unknown_formats(aggregate_sweep):
    done = subprocess.run([sys.executable, "-m", "dustagg.plot", aggregate_sweep, "--formats", "pdf,gif"],
                          capture_output=True, text=True)
    assert done.returncode == 2 and "not gif" in done.stderr
