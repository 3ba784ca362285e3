"""``python3 -m dustagg.plot DIR``: the figures of an erosion sweep's output directory, or of the accuracy
benchmark's, as PDF, SVG and PNG in DIR/figures (``dustagg plot DIR`` calls this).

Erosion sweeps: ``epsilon_vs_velocity`` (first barrages, each target and variant, with the fits and v_AE),
and where the sweep has them ``epsilon_vs_velocity_by_size`` and ``crossover_vs_size`` (several projectile
sizes), ``passivation`` (several barrages) and ``fragment_sizes`` (results with the fragments' sizes).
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
    return out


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
    parser.add_argument("directory", type=Path, help="output directory of dustagg erode or dustagg_bench_accuracy")
    parser.add_argument("--formats", default="pdf,svg,png", help="comma-separated file formats (default: pdf,svg,png)")
    parser.add_argument("--dpi", type=int, default=200, help="resolution of the PNG files (default: 200)")
    args = parser.parse_args(argv)
    formats = [f for f in args.formats.split(",") if f]
    unknown = sorted(set(formats) - {"pdf", "svg", "png"})
    if unknown or not formats:
        print(f"dustagg plot: error: --formats takes pdf, svg and png, not {','.join(unknown) or 'nothing'}", file=sys.stderr)
        return 2
    try:
        planned = figures_of(args.directory)
        written = []
        for stem, make in planned:
            figures.save_figure(make(), args.directory / "figures", stem, formats, args.dpi)
            written.append(stem)
    except (OSError, ValueError, KeyError) as e:
        print(f"dustagg plot: error: {e}", file=sys.stderr)
        return 1
    print(f"{len(written)} figures ({', '.join(formats)}) in {args.directory / 'figures'}: {', '.join(written)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
