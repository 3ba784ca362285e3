"""``python3 -m dustagg.size_trend DIR [DIR ...]``: how the fit of epsilon(v) moves with the target's size,
and what it gives at the paper's sizes.

Reads the fits of one or more erosion sweeps (finished, or ``dustagg erode --interim``), groups the fitted
series of single-monomer projectiles by the targets' kind (``target_kind``) and size (``n_target`` of the
first barrage), and fits each of a, b and v_AE per kind with

    q(N) = q_inf + c N^(-1/3),

weighted by the fits' errors: a finite-size term in 1/R, the share of a compact target's monomers near its
surface. Errors come from the covariance of the weighted fit, scaled up by the reduced chi^2 where the
points scatter more than their errors allow (and not down where they scatter less). The fitted law is
then evaluated at each kind's size in the paper (``--at KIND=N``, default PCA 8e4, BAM2 1.5e5, BCCA 6e4
monomers), with the error propagated from the covariance. With two sizes the law goes through both
points; an extrapolation over a factor of 50 or more in N rests on the form of the law, which is why the
table also gives the value at the largest size measured.

Prints a Markdown table; ``--figure DIR`` also saves there (PDF, SVG, PNG) ``size_trend`` (v_AE against
N^(-1/3)) and, per kind, ``epsilon_vs_velocity_KIND`` (dustagg plot's figure for that kind's targets).
"""
from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
from matplotlib.figure import Figure

from . import figures
from .figures import save_figure
from .readers import Fits, Sweep, Table, read_sweep

EXPONENT = -1.0 / 3.0
PAPER_SIZES = {"pca": 8e4, "bam2": 1.5e5, "bcca": 6e4}
QUANTITIES = (("a_per_m_s", "a (s/m)"), ("b", "b"), ("v_AE_m_s", "v_AE (m/s)"))


@dataclass
class SizeLaw:
    """q(N) = q_inf + c N^EXPONENT with the covariance of (q_inf, c)."""

    q_inf: float
    c: float
    covariance: np.ndarray
    points: int

    def at(self, n: float) -> Tuple[float, float]:
        """The law and its standard error at N = n."""
        jacobian = np.array([1.0, n ** EXPONENT])
        return self.q_inf + self.c * n ** EXPONENT, math.sqrt(float(jacobian @ self.covariance @ jacobian))


def fit_size_law(sizes: Sequence[float], values: Sequence[float], errors: Sequence[float]) -> SizeLaw:
    """Weighted least squares of q = q_inf + c N^EXPONENT over two or more distinct sizes."""
    n = np.asarray(sizes, dtype=float)
    q = np.asarray(values, dtype=float)
    sigma = np.asarray(errors, dtype=float)
    if len(np.unique(n)) < 2:
        raise ValueError(f"a size law needs two or more distinct sizes, got {sorted(set(n.tolist()))}")
    if not np.all(np.isfinite(sigma)) or np.any(sigma <= 0.0):
        raise ValueError(f"every point needs a positive, finite error, got {sigma.tolist()}")
    design = np.column_stack([np.ones_like(n), n ** EXPONENT]) / sigma[:, None]
    covariance = np.linalg.inv(design.T @ design)
    q_inf, c = covariance @ design.T @ (q / sigma)
    dof = len(n) - 2
    if dof > 0:
        chi2 = float(np.sum(((q - q_inf - c * n ** EXPONENT) / sigma) ** 2))
        covariance = covariance * max(1.0, chi2 / dof)
    return SizeLaw(float(q_inf), float(c), covariance, len(n))


@dataclass
class Series:
    kind: str
    size: int
    target: str
    values: Dict[str, Tuple[float, float]]  # quantity -> (value, error)


def series_of(directories: Sequence[Path], variant: Optional[str] = None) -> List[Series]:
    """The fitted single-monomer series of the sweeps, one per target (and the variant asked for, or the
    only one)."""
    out: List[Series] = []
    for directory in directories:
        sweep = read_sweep(directory)
        first = sweep.results.select(barrage=1, projectile_size=1)
        for fit in sweep.fits.epsilon:
            if fit.projectile_size != 1 or not fit.has_line or (variant is not None and fit.variant != variant):
                continue
            rows = first.select(target=fit.target, variant=fit.variant)
            values = {"a_per_m_s": (fit.a_per_m_s, fit.a_error_per_m_s), "b": (fit.b, fit.b_error),
                      "v_AE_m_s": (fit.v_AE_m_s, fit.v_AE_error_m_s)}
            out.append(Series(str(rows["target_kind"][0]), int(np.median(rows["n_target"])), fit.target, values))
    if not out:
        raise ValueError("no fitted series of single monomers in " + ", ".join(map(str, directories)))
    targets = [s.target for s in out]
    if len(set(targets)) < len(targets):
        raise ValueError("a target has several fitted variants: choose one with --variant")
    return out


def size_laws(series: Sequence[Series]) -> Dict[str, Dict[str, SizeLaw]]:
    """Per kind with two or more sizes, the law of each quantity."""
    laws: Dict[str, Dict[str, SizeLaw]] = {}
    for kind in sorted({s.kind for s in series}):
        of_kind = sorted((s for s in series if s.kind == kind), key=lambda s: s.size)
        if len({s.size for s in of_kind}) < 2:
            continue
        laws[kind] = {}
        for quantity, _ in QUANTITIES:
            points = [(s.size, *s.values[quantity]) for s in of_kind if s.values[quantity][1] is not None]
            laws[kind][quantity] = fit_size_law(*zip(*points))
    if not laws:
        raise ValueError("no target kind has fits at two or more sizes: " +
                         ", ".join(f"{s.target} ({s.kind}, {s.size})" for s in series))
    return laws


def _pm(value: float, error: float) -> str:
    return f"{value:.3g} ± {error:.2g}"


def markdown_table(series: Sequence[Series], laws: Dict[str, Dict[str, SizeLaw]], at: Dict[str, float]) -> str:
    lines = ["| kind | N | " + " | ".join(label for _, label in QUANTITIES) + " |",
             "|---|---|" + "---|" * len(QUANTITIES)]
    for kind in sorted({s.kind for s in series}):
        for s in sorted((s for s in series if s.kind == kind), key=lambda s: s.size):
            lines.append(f"| {kind} | {s.size} | " + " | ".join(_pm(*s.values[q]) for q, _ in QUANTITIES) + " |")
        if kind in laws and kind in at:
            cells = [_pm(*laws[kind][q].at(at[kind])) for q, _ in QUANTITIES]
            lines.append(f"| {kind} | **{at[kind]:.3g}** (q_inf + c N^-1/3) | " + " | ".join(f"**{c}**" for c in cells) + " |")
    return "\n".join(lines)


def size_trend_figure(series: Sequence[Series], laws: Dict[str, Dict[str, SizeLaw]], at: Dict[str, float]) -> Figure:
    """v_AE against N^(-1/3) per kind: the points, the law, and its value at the paper's size."""
    figure = Figure(figsize=(6.4, 4.6), layout="constrained")
    axes = figure.add_subplot()
    axes.set_xlabel(r"$N^{-1/3}$ (target monomers)")
    axes.set_ylabel(r"$v_{\mathrm{A\to E}}$ (m s$^{-1}$)")
    axes.set_title("accretion-to-erosion velocity against target size")
    for kind in sorted({s.kind for s in series}):
        of_kind = sorted((s for s in series if s.kind == kind), key=lambda s: s.size)
        x = np.array([s.size ** EXPONENT for s in of_kind])
        y = np.array([s.values["v_AE_m_s"] for s in of_kind], dtype=float)
        points = axes.errorbar(x, y[:, 0], yerr=y[:, 1], fmt="o", capsize=3, label=kind)
        points.lines[0].set_gid("data")
        if kind in laws:
            law = laws[kind]["v_AE_m_s"]
            n_far = at.get(kind, max(s.size for s in of_kind))
            n_line = np.geomspace(n_far, min(s.size for s in of_kind), 50)
            line, = axes.plot(n_line ** EXPONENT, [law.at(n)[0] for n in n_line], "--", color=points.lines[0].get_color())
            line.set_gid("fit")
            if kind in at:
                value, error = law.at(at[kind])
                paper = axes.errorbar([at[kind] ** EXPONENT], [value], yerr=[error], fmt="s", mfc="none",
                                      color=points.lines[0].get_color(), capsize=3)
                paper.lines[0].set_gid("extrapolated")
    axes.set_xlim(left=0.0)
    axes.legend(fontsize="small")
    return figure


def kind_sweeps(directories: Sequence[Path]) -> Dict[str, Sweep]:
    """The targets of each kind, from every sweep given, as one sweep (for dustagg plot's epsilon(v) figure
    per kind)."""
    sweeps = [read_sweep(d) for d in directories]
    out: Dict[str, Sweep] = {}
    for kind in sorted({str(k) for sweep in sweeps for k in sweep.results["target_kind"]}):
        parts = [(sweep, sweep.results.select(target_kind=kind)) for sweep in sweeps]
        parts = [(sweep, rows) for sweep, rows in parts if rows.rows > 0]
        columns = set.intersection(*(set(rows) for _, rows in parts))
        rows = Table({c: np.concatenate([r[c] for _, r in parts]) for c in sorted(columns)})
        targets = set(rows["target"].tolist())
        fits = Fits([f for sweep, _ in parts for f in sweep.fits.epsilon if f.target in targets])
        out[kind] = Sweep(parts[0][0].directory, rows, fits)
    return out


def _size_option(text: str) -> Tuple[str, float]:
    kind, _, n = text.partition("=")
    try:
        return kind, float(n)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--at {text}: give KIND=N, e.g. pca=8e4") from None


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python3 -m dustagg.size_trend", description=__doc__.split("\n\n")[0])
    parser.add_argument("directories", nargs="+", type=Path, help="sweep output directories (or --interim ones)")
    parser.add_argument("--variant", help="the variant to use (default: every fitted one must be the only one per target)")
    parser.add_argument("--at", action="append", type=_size_option, default=[], metavar="KIND=N",
                        help="the size to extrapolate a kind to (default: the paper's: pca=8e4, bam2=1.5e5, bcca=6e4)")
    parser.add_argument("--figure", type=Path, help="save the figure size_trend.{pdf,svg,png} in this directory")
    args = parser.parse_args(argv)
    try:
        series = series_of(args.directories, args.variant)
        laws = size_laws(series)
    except (ValueError, OSError) as e:
        print(f"dustagg.size_trend: error: {e}", file=sys.stderr)
        return 1
    at = dict(PAPER_SIZES, **dict(args.at))
    print(markdown_table(series, laws, at))
    if args.figure:
        drawn = [("size_trend", size_trend_figure(series, laws, at))]
        drawn += [(f"epsilon_vs_velocity_{kind}", figures.epsilon_vs_velocity(sweep))
                  for kind, sweep in kind_sweeps(args.directories).items()]
        for stem, figure in drawn:
            for path in save_figure(figure, args.figure, stem):
                print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
