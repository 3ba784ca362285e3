"""The erosion study's figures (and the accuracy benchmark's) as matplotlib Figures.

Each function takes what a reader returned and gives a :class:`matplotlib.figure.Figure` that the
caller may restyle, combine or save (:func:`save_figure` writes PDF, SVG and PNG). Points are the mean
over seeds with the standard error of the mean as error bars; fitted lines come from the sweep's
``fits.json`` (fitted once, by dustagg), never refitted here. Artists carry a ``gid`` saying what they
show (``"data"``, ``"fit"``, ``"v_AE"``) so that scripts and tests can find them.
"""
from __future__ import annotations

import itertools
import os
import tempfile
from pathlib import Path
from typing import Iterable, List, Optional, Sequence, Tuple

import matplotlib
import numpy as np
from matplotlib.figure import Figure

from .readers import EpsilonFit, Sweep, Table, fragment_sizes as sizes_of

EPSILON = r"erosion efficiency $\varepsilon$"
VELOCITY = r"impact velocity $v$ (m s$^{-1}$)"
V_AE = r"$v_{\mathrm{A\to E}}$"


def mean_and_error(x: np.ndarray, y: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per distinct x: the mean of y and its standard error (0 where there is a single value)."""
    xs = np.unique(x)
    means, errors = [], []
    for value in xs:
        ys = y[x == value]
        means.append(ys.mean())
        errors.append(ys.std(ddof=1) / np.sqrt(len(ys)) if len(ys) > 1 else 0.0)
    return xs, np.asarray(means), np.asarray(errors)


def _plus_minus(value: float, error: float) -> str:
    return f"{value:.3g} \u00b1 {error:.2g}"


def _series_label(target: str, variant: str, size: Optional[int] = None) -> str:
    return f"{target}, {variant}" + (f", N = {size}" if size is not None else "")


def _new_axes(title: str, x_label: str, y_label: str):
    figure = Figure(figsize=(6.4, 4.6), layout="constrained")
    axes = figure.add_subplot()
    axes.set_title(title)
    axes.set_xlabel(x_label)
    axes.set_ylabel(y_label)
    return figure, axes


def left_out_of_fit(rows: Table, fit: Optional[EpsilonFit]) -> np.ndarray:
    """The barrages dustagg left out of the fit: ended by max_duration with projectiles that never arrived
    (as results.cpp decides; none when the sweep fitted them anyway, run.fit_unresolved)."""
    if "unresolved_projectile_monomers" not in rows or (fit is not None and fit.rows_left_out == 0):
        return np.zeros(rows.rows, dtype=bool)
    return (rows["ended_by"] == "max_duration") & (rows["unresolved_projectile_monomers"] > 0)


def _draw_epsilon_series(axes, rows: Table, fit: Optional[EpsilonFit], label: str, colour) -> None:
    """One series of epsilon(v): points with error bars (the barrages fitted), hollow points for those left
    out, the fitted line with its equation, and v_AE."""
    left_out = left_out_of_fit(rows, fit)
    fitted = rows.where(~left_out)
    v, eps, err = mean_and_error(fitted["velocity_m_s"], fitted["epsilon"])
    points = axes.errorbar(v, eps, yerr=err, fmt="o", color=colour, capsize=3, label=label)
    points.lines[0].set_gid("data")
    if left_out.any():
        hollow, = axes.plot(rows["velocity_m_s"][left_out], rows["epsilon"][left_out], "o", color=colour, mfc="none",
                            label="not fitted: projectiles never arrived")
        hollow.set_gid("left_out")
    if fit is None or not fit.has_line:
        return
    v_line = np.linspace(0.0, 1.05 * rows["velocity_m_s"].max(), 100)
    sign = "-" if fit.b < 0 else "+"
    equation = (rf"$\varepsilon = ({_plus_minus(fit.a_per_m_s, fit.a_error_per_m_s)})\,v"
                rf" {sign} ({_plus_minus(abs(fit.b), fit.b_error)})$")
    line, = axes.plot(v_line, fit.a_per_m_s * v_line + fit.b, "-", color=colour, label=equation)
    line.set_gid("fit")
    if fit.a_per_m_s > 0 and fit.v_AE_m_s is not None:
        mark = axes.errorbar([fit.v_AE_m_s], [0.0], xerr=[fit.v_AE_error_m_s], fmt="D", color=colour, mfc="white",
                             capsize=3, label=rf"{V_AE} = {_plus_minus(fit.v_AE_m_s, fit.v_AE_error_m_s)} m s$^{{-1}}$")
        mark.lines[0].set_gid("v_AE")


def _first_barrages(sweep: Sweep) -> Table:
    return sweep.results.select(barrage=1.0)


def projectile_sizes(sweep: Sweep) -> List[int]:
    return sorted({int(n) for n in sweep.results["projectile_size"]})


def epsilon_vs_velocity(sweep: Sweep, projectile_size: Optional[int] = None) -> Figure:
    """epsilon against v for each target and damping variant, first barrages, with the fits and v_AE
    (the paper's Fig. 7; on a cake sweep the calibration figure). ``projectile_size``: default the smallest."""
    size = projectile_sizes(sweep)[0] if projectile_size is None else projectile_size
    rows = _first_barrages(sweep).select(projectile_size=float(size))
    what = "cake" if sweep.protocol.startswith("cake") else "free aggregates"
    title = f"{sweep.name}: {what}" + (f", projectiles of N = {size}" if size > 1 else ", monomer projectiles")
    figure, axes = _new_axes(title, VELOCITY, EPSILON)
    for (target, variant), colour in zip(rows.unique("target", "variant"), _colours()):
        _draw_epsilon_series(axes, rows.select(target=target, variant=variant), sweep.fits.epsilon_fit(target, variant, size),
                             _series_label(target, variant), colour)
    _finish(axes)
    return figure


def epsilon_vs_velocity_by_size(sweep: Sweep, target: Optional[str] = None, variant: Optional[str] = None) -> Figure:
    """epsilon against v for each projectile size N on one target and variant (default: the first)."""
    first = _first_barrages(sweep)
    target_variant = first.unique("target", "variant")
    target = target or target_variant[0][0]
    variant = variant or next(v for t, v in target_variant if t == target)
    rows = first.select(target=target, variant=variant)
    figure, axes = _new_axes(f"{sweep.name}: {target}, {variant}, by projectile size", VELOCITY, EPSILON)
    for size, colour in zip(sorted({int(n) for n in rows["projectile_size"]}), _colours()):
        _draw_epsilon_series(axes, rows.select(projectile_size=float(size)), sweep.fits.epsilon_fit(target, variant, size),
                             f"N = {size}", colour)
    _finish(axes)
    return figure


def passivation(sweep: Sweep) -> Figure:
    """epsilon against the cumulative projectile mass of a passivation series (the paper's Figs. 3, 5, 8)."""
    rows = sweep.results
    figure, axes = _new_axes(f"{sweep.name}: passivation", "cumulative projectile mass (monomer masses)", EPSILON)
    keys = rows.unique("target", "variant", "projectile_size", "velocity_m_s")
    for (target, variant, size, v), colour in zip(keys, _colours()):
        series = rows.select(target=target, variant=variant, projectile_size=size, velocity_m_s=v)
        mass, eps, err = mean_and_error(series["cumulative_projectile_monomers"], series["epsilon"])
        label = _series_label(target, variant, int(size) if size > 1 else None) + f", {v:g} m s$^{{-1}}$"
        points = axes.errorbar(mass, eps, yerr=err, fmt="o-", color=colour, capsize=3, label=label)
        points.lines[0].set_gid("data")
    _finish(axes)
    return figure


def crossover_vs_size(sweep: Sweep) -> Figure:
    """v_AE against projectile size N with the fit v_AE = c N^p + d (the paper's Fig. 10)."""
    figure, axes = _new_axes(f"{sweep.name}: accretion-to-erosion velocity", "projectile size $N$ (monomers)",
                             rf"{V_AE} (m s$^{{-1}}$)")
    axes.set_xscale("log")
    for (target, variant), colour in zip(sorted({(f.target, f.variant) for f in sweep.fits.epsilon}), _colours()):
        fits = [f for f in sweep.fits.epsilon
                if (f.target, f.variant) == (target, variant) and f.has_line and f.a_per_m_s > 0]
        if not fits:
            continue
        sizes = np.asarray([f.projectile_size for f in fits], dtype=float)
        v_AE = np.asarray([f.v_AE_m_s for f in fits], dtype=float)
        v_AE_error = np.asarray([f.v_AE_error_m_s for f in fits], dtype=float)
        points = axes.errorbar(sizes, v_AE, yerr=v_AE_error, fmt="o",
                               color=colour, capsize=3, label=_series_label(target, variant))
        points.lines[0].set_gid("data")
        power = next((c for c in sweep.fits.crossover if (c.target, c.variant) == (target, variant) and c.has_power_law), None)
        if power is not None:
            n = np.geomspace(sizes.min(), sizes.max(), 100)
            line, = axes.plot(n, power.c_m_s * n ** power.p + power.d_m_s, "-", color=colour,
                              label=rf"{V_AE} = {power.c_m_s:.3g} $N^{{{power.p:.3g}}}$ {'-' if power.d_m_s < 0 else '+'}"
                                    rf" {abs(power.d_m_s):.3g} m s$^{{-1}}$")
            line.set_gid("fit")
    sizes_drawn = sorted({f.projectile_size for f in sweep.fits.epsilon})
    axes.set_xticks(sizes_drawn, [str(n) for n in sizes_drawn])
    axes.minorticks_off()
    _finish(axes, zero_line=False)
    return figure


def has_cake_heights(sweep: Sweep) -> bool:
    return "cake_height_um" in sweep.results


def epsilon_vs_cake_height(sweeps: Sequence[Sweep]) -> Figure:
    """epsilon against the cake's height (first barrages, mean over each target's seeds with its standard
    error), a line per sweep, variant and velocity: how thickness, base and run length move epsilon
    (docs/reproduction.md, part 4). Needs cake sweeps (their ``cake_height_um`` column)."""
    lacking = [sweep.name for sweep in sweeps if not has_cake_heights(sweep)]
    if lacking:
        raise ValueError(f"epsilon against cake height needs cake sweeps; {', '.join(lacking)} has no cake_height_um column")
    figure, axes = _new_axes("erosion efficiency against cake height", r"cake height ($\mu$m)", EPSILON)
    colours = _colours()
    for sweep in sweeps:
        first = _first_barrages(sweep)
        for (variant, v), colour in zip(first.unique("variant", "velocity_m_s"), colours):
            rows = first.select(variant=variant, velocity_m_s=v)
            targets, eps, errors = mean_and_error(rows["target"], rows["epsilon"])
            heights = np.asarray([rows.select(target=t)["cake_height_um"].mean() for t in targets])
            order = np.argsort(heights)
            points = axes.errorbar(heights[order], eps[order], yerr=errors[order],
                                   fmt="o-", color=colour, capsize=3, label=f"{sweep.name}, {variant}, {v:g} m s$^{{-1}}$")
            points.lines[0].set_gid("data")
    _finish(axes)
    return figure


def size_classes(largest: int) -> List[int]:
    """The fragment-size classes' lower bounds, 1, 2, 4, ... (class [2^k, 2^(k+1) - 1]) up to one holding `largest`."""
    return [1 << k for k in range(max(largest, 1).bit_length())]


def fragment_mass_by_size(rows: Table, column: str, skip_largest: bool) -> Tuple[List[int], np.ndarray]:
    """Monomers in fragments of each size class (size_classes) per projectile monomer, the mean over the
    rows, from a results column such as ``fragment_sizes`` (the largest of each row left out where
    skip_largest: the body). Returns the classes' lower bounds and the means."""
    per_row = []
    for text in rows[column]:
        sizes = sizes_of(str(text))
        per_row.append(sizes[1:] if skip_largest else sizes)
    classes = size_classes(max((max(s) for s in per_row if s), default=1))
    mass = np.zeros((len(per_row), len(classes)))
    for r, (sizes, n_p) in enumerate(zip(per_row, rows["projectile_monomers"])):
        for size in sizes:
            mass[r, size.bit_length() - 1] += size / n_p  # the class from 2^k holds 2^k ... 2^(k+1) - 1
    return classes, mass.mean(axis=0)


def fragment_sizes(sweep: Sweep, target: Optional[str] = None, variant: Optional[str] = None) -> Figure:
    """Where the mass that leaves goes, by fragment size: for each projectile size N (a panel) and speed (a
    line), the monomers per projectile monomer in fragments of each size class, first barrages, the mean
    over seeds: target fragments apart from the largest (solid; ``gid`` "data") and fragments of projectile
    monomers alone (dotted; "bounced"). Needs the results columns fragment_sizes and bounced_fragment_sizes."""
    first = _first_barrages(sweep)
    target_variant = first.unique("target", "variant")
    target = target or target_variant[0][0]
    variant = variant or next(v for t, v in target_variant if t == target)
    rows = first.select(target=target, variant=variant)
    sizes = sorted({int(n) for n in rows["projectile_size"]})
    figure = Figure(figsize=(3.2 * min(len(sizes), 3), 2.9 * ((len(sizes) + 2) // 3) + 0.6), layout="constrained")
    figure.suptitle(f"{sweep.name}: {target}, {variant}: fragments by size")
    speeds = sorted({float(v) for v in rows["velocity_m_s"]})
    colours = matplotlib.colormaps["viridis"](np.linspace(0.0, 0.9, len(speeds)))
    for panel, size in enumerate(sizes):
        axes = figure.add_subplot((len(sizes) + 2) // 3, min(len(sizes), 3), panel + 1)
        axes.set_title(f"N = {size}", fontsize="medium")
        axes.set_xscale("log", base=2)
        axes.set_yscale("log")
        for v, colour in zip(speeds, colours):
            series = rows.select(projectile_size=float(size), velocity_m_s=v)
            for column, skip, style, gid in (("fragment_sizes", True, "o-", "data"), ("bounced_fragment_sizes", False, "s:", "bounced")):
                classes, mass = fragment_mass_by_size(series, column, skip)
                shown = mass > 0
                if shown.any():
                    line, = axes.plot(np.asarray(classes)[shown], mass[shown], style, color=colour,
                                      markersize=3, label=f"{v:g} m s$^{{-1}}$" if gid == "data" else None)
                    line.set_gid(gid)
        axes.set_xlabel("fragment size (monomers, class from)")
        if panel % 3 == 0:
            axes.set_ylabel("monomers per projectile monomer")
    handles, labels = max((a.get_legend_handles_labels() for a in figure.axes), key=lambda hl: len(hl[0]))
    if handles:  # the speeds once, from the panel that shows the most of them
        figure.axes[-1].legend(handles, labels, fontsize="x-small")
    return figure


def _colours() -> Iterable:
    """The colour cycle of the style in force, repeated as often as needed."""
    return itertools.cycle(matplotlib.rcParams["axes.prop_cycle"].by_key()["color"])


def _finish(axes, zero_line: bool = True) -> None:
    if zero_line:  # epsilon = 0 separates accretion from erosion
        axes.axhline(0.0, color="0.6", linewidth=0.8, zorder=0)
    if axes.get_legend_handles_labels()[0]:
        axes.legend(fontsize="small")


# The accuracy benchmark (docs/accuracy.md): error against cost for each knob.
_ERROR_COLUMNS = {"error_restitution_1": "restitution at 1 m s$^{-1}$", "error_restitution_10": "restitution at 10 m s$^{-1}$",
                  "error_restitution_60": "restitution at 60 m s$^{-1}$", "error_sticking_velocity": "sticking velocity",
                  "energy_residual": "energy-balance residual"}
_COST = r"cost (s per simulated $\mu$s, BAM2 $10^4$)"


def _accuracy_knob(accuracy: dict, knob: str, title: str, columns: Sequence[str]) -> Figure:
    figure, axes = _new_axes(title, _COST, "relative error")
    axes.set_xscale("log")
    axes.set_yscale("log")
    points = [p for p in accuracy["points"] if p["knob"] == knob]
    for column in columns:
        xy = [(p["cost_s_per_simulated_us"], p[column]) for p in points if p.get(column) is not None and p[column] > 0]
        if xy:
            line, = axes.plot(*zip(*xy), "o-", label=_ERROR_COLUMNS[column])
            line.set_gid("data")
    defaults = [p for p in points if p.get("default")]
    for p in defaults:
        axes.axvline(p["cost_s_per_simulated_us"], color="0.5", linestyle=":", label=f"default ({p['value']})")
    axes.legend(fontsize="small")
    return figure


def accuracy_dt(accuracy: dict) -> Figure:
    return _accuracy_knob(accuracy, "dt", r"time step: error against cost ($P_s/10$ ... $P_s/320$)", list(_ERROR_COLUMNS))


def accuracy_newton(accuracy: dict) -> Figure:
    return _accuracy_knob(accuracy, "newton", "Newton iterations of the contact radius: error against cost",
                          [c for c in _ERROR_COLUMNS if c != "energy_residual"])


def accuracy_solvers(accuracy: dict) -> Figure:
    figure, axes = _new_axes("contact-radius solvers", "ns per solve", "largest relative error in $a$")
    axes.set_xscale("log")
    axes.set_yscale("log")
    for s in accuracy["solvers"]:
        # An exact solver's error of 0 is drawn at 1e-17, below double precision, to stay on the log axis.
        line, = axes.plot([s["ns_per_solve"]], [max(s["max_relative_error"], 1e-17)], "o", label=s["solver"])
        line.set_gid("data")
    axes.legend(fontsize="small")
    return figure


def save_figure(figure: Figure, directory: os.PathLike, stem: str,
                formats: Sequence[str] = ("pdf", "svg", "png"), dpi: int = 200) -> List[Path]:
    """Writes ``directory/stem.FORMAT`` for each format, each replaced atomically (a reader never sees a
    half-written figure). Returns the paths."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    written = []
    for fmt in formats:
        target = directory / f"{stem}.{fmt}"
        handle, staging = tempfile.mkstemp(prefix=f".{stem}.", suffix=f".{fmt}", dir=directory)
        os.close(handle)
        try:
            with matplotlib.rc_context({"svg.hashsalt": "dustagg"}):  # SVG ids from a fixed salt, not at random
                figure.savefig(staging, format=fmt, dpi=dpi, metadata=_reproducible_metadata(fmt))
            os.replace(staging, target)
        except BaseException:
            os.unlink(staging)
            raise
        written.append(target)
    return written


def _reproducible_metadata(fmt: str) -> Optional[dict]:
    """No creation date in the file, so the same data give the same bytes."""
    return {"pdf": {"CreationDate": None}, "svg": {"Date": None}}.get(fmt)
