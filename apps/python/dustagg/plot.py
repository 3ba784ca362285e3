"""``python3 -m dustagg.plot DIR``: the figures of an erosion sweep's output directory, or of the accuracy
benchmark's, as PDF, SVG and PNG in DIR/figures (``dustagg plot DIR`` calls this).
``python3 -m dustagg.plot DIR DIR ... --output OUT``: the figures that set several sweeps side by side, in
OUT/figures.

Erosion sweeps: ``epsilon_vs_velocity`` (first barrages, each target and variant, with the fits and v_AE),
and where the sweep has them ``epsilon_vs_velocity_by_size`` and ``crossover_vs_size`` (several projectile
sizes), ``passivation`` (several barrages), ``fragment_sizes`` (results with the fragments' sizes) and
``epsilon_vs_cake_height`` (cakes of several heights). Several cake sweeps: ``epsilon_vs_cake_height``.
Accuracy benchmark: ``accuracy_dt``, ``accuracy_newton``, ``accuracy_solver``.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Callable, List, Tuple

from matplotlib.figure import Figure

from . import figures
from .readers import read_accuracy, read_sweep

FigureList = List[Tuple[str, Callable[[], Figure]]]


def sweep_figures(directory: Path) -> FigureList:
    sweep = read_sweep(directory)
    out: FigureList = [("epsilon_vs_velocity", lambda: figures.epsilon_vs_velocity(sweep))]
    if len(figures.projectile_sizes(sweep)) > 1:
        out.append(("epsilon_vs_velocity_by_size", lambda: figures.epsilon_vs_velocity_by_size(sweep)))
        out.append(("crossover_vs_size", lambda: figures.crossover_vs_size(sweep)))
    if "fragment_sizes" in sweep.results:
        out.append(("fragment_sizes", lambda: figures.fragment_sizes(sweep)))
    if sweep.results["barrage"].max() > 1:
        out.append(("passivation", lambda: figures.passivation(sweep)))
    if figures.has_cake_heights(sweep) and len(sweep.results.unique("target")) > 1:
        out.append(("epsilon_vs_cake_height", lambda: figures.epsilon_vs_cake_height([sweep])))
    return out


def comparison_figures(directories: List[Path]) -> FigureList:
    sweeps = [read_sweep(d) for d in directories]
    return [("epsilon_vs_cake_height", lambda: figures.epsilon_vs_cake_height(sweeps))]


def accuracy_figures(directory: Path) -> FigureList:
    accuracy = read_accuracy(directory)
    return [("accuracy_dt", lambda: figures.accuracy_dt(accuracy)),
            ("accuracy_newton", lambda: figures.accuracy_newton(accuracy)),
            ("accuracy_solver", lambda: figures.accuracy_solvers(accuracy))]


def figures_of(directory: Path) -> FigureList:
    if (directory / "accuracy.json").is_file():
        return accuracy_figures(directory)
    if any((directory / name).exists() for name in ("results.h5", "results.csv", "runs")):
        return sweep_figures(directory)
    raise ValueError(f"'{directory}' is not the output of dustagg erode or of dustagg_bench_accuracy "
                     "(no results.h5, results.csv, runs/ or accuracy.json)")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python3 -m dustagg.plot", description=__doc__.split("\n\n")[0])
    parser.add_argument("directories", type=Path, nargs="+", metavar="directory",
                        help="output directory of dustagg erode or dustagg_bench_accuracy; several sweeps: set side by side")
    parser.add_argument("--output", type=Path, help="with several directories: where the figures go (OUT/figures)")
    parser.add_argument("--formats", default="pdf,svg,png", help="comma-separated file formats (default: pdf,svg,png)")
    parser.add_argument("--dpi", type=int, default=200, help="resolution of the PNG files (default: 200)")
    args = parser.parse_args(argv)
    formats = [f for f in args.formats.split(",") if f]
    unknown = sorted(set(formats) - {"pdf", "svg", "png"})
    if unknown or not formats:
        print(f"dustagg plot: error: --formats takes pdf, svg and png, not {','.join(unknown) or 'nothing'}", file=sys.stderr)
        return 2
    several = len(args.directories) > 1
    if several != (args.output is not None):
        print("dustagg plot: error: " + ("several directories are set side by side into --output OUT: give it" if several
                                         else "--output is for several directories; one directory's figures go into it"),
              file=sys.stderr)
        return 2
    out = (args.output if several else args.directories[0]) / "figures"
    try:
        planned = comparison_figures(args.directories) if several else figures_of(args.directories[0])
        written = []
        for stem, make in planned:
            figures.save_figure(make(), out, stem, formats, args.dpi)
            written.append(stem)
    except (OSError, ValueError, KeyError) as e:
        print(f"dustagg plot: error: {e}", file=sys.stderr)
        return 1
    print(f"{len(written)} figures ({', '.join(formats)}) in {out}: {', '.join(written)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
