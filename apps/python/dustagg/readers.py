"""Readers for the files dustagg writes, into NumPy arrays named with their SI units.

* erosion sweeps: ``results.h5`` / ``results.csv`` / ``runs/*.json`` (:func:`read_results`),
  ``fits.json`` (:func:`read_fits`), the whole output directory (:func:`read_sweep`);
* ``summary.json`` of ``dustagg run`` and ``dustagg pair`` (:func:`read_summary`);
* H5MD trajectories and samples (:func:`read_trajectory`, :func:`read_sample`);
* ``accuracy.json`` of the accuracy benchmark (:func:`read_accuracy`).
"""
from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, Iterable, List, Mapping, Optional, Sequence, Union

import h5py
import numpy as np

PathLike = Union[str, Path]


class Table(Mapping):
    """Columns of equal length by name (a results table): ``table["velocity_m_s"]`` is a NumPy array."""

    def __init__(self, columns: Dict[str, np.ndarray]):
        lengths = {len(v) for v in columns.values()}
        if len(lengths) > 1:
            raise ValueError(f"columns of unequal lengths {sorted(lengths)}")
        self._columns = dict(columns)

    def __getitem__(self, name: str) -> np.ndarray:
        return self._columns[name]

    def __iter__(self):
        return iter(self._columns)

    def __len__(self) -> int:
        return len(self._columns)

    @property
    def rows(self) -> int:
        return len(next(iter(self._columns.values()))) if self._columns else 0

    def where(self, mask: np.ndarray) -> "Table":
        """The rows where ``mask`` is true."""
        return Table({name: values[mask] for name, values in self._columns.items()})

    def select(self, **equal) -> "Table":
        """The rows whose columns equal the given values, e.g. ``select(target="pca", barrage=1)``."""
        mask = np.ones(self.rows, dtype=bool)
        for name, value in equal.items():
            mask &= self._columns[name] == value
        return self.where(mask)

    def unique(self, *names: str) -> List[tuple]:
        """The distinct combinations of the named columns, in sorted order."""
        return sorted({tuple(row) for row in zip(*(self._columns[n].tolist() for n in names))})


def _column(values: Sequence) -> np.ndarray:
    """Whole numbers (counts, seeds: JSON integers) as int64, other numbers as float64, anything else as
    str. (A CSV cell does not say whether it is whole: CSV numbers are float64.)"""
    if values and all(isinstance(v, int) and not isinstance(v, bool) for v in values):
        return np.asarray(values, dtype=np.int64)
    try:
        return np.asarray([float(v) for v in values], dtype=np.float64)
    except (TypeError, ValueError):
        return np.asarray([str(v) for v in values], dtype=str)


def _results_from_h5(path: Path) -> Table:
    with h5py.File(path, "r") as f:
        group = f["results"]
        columns = {}
        for name, dataset in group.items():
            data = dataset[()]
            if data.dtype.kind in "OSU":  # variable-length strings come back as bytes
                data = np.asarray([v.decode() if isinstance(v, bytes) else str(v) for v in data], dtype=str)
            columns[name] = data
    # HDF5 lists members alphabetically; the CSV and the run files keep dustagg's column order.
    return Table(columns)


def _results_from_csv(path: Path) -> Table:
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise ValueError(f"'{path}' is empty")
    header, body = rows[0], rows[1:]
    return Table({name: _column([row[k] for row in body]) for k, name in enumerate(header)})


def _results_from_run_files(files: Iterable[Path]) -> Table:
    names: List[str] = []
    cells: Dict[str, list] = {}
    for path in files:
        with open(path) as f:
            for row in json.load(f)["rows"]:  # a run file: {"rows": [{column: value, ...}, ...]}
                for name, value in row.items():
                    if name not in cells:
                        names.append(name)
                        cells[name] = []
                    cells[name].append(value)
    return Table({name: _column(cells[name]) for name in names})


def fragment_sizes(distribution: str) -> List[int]:
    """The sizes of a results cell such as ``fragment_sizes`` ("size:count" pairs, largest first), one per
    fragment: "1097:1 3:1 1:2" -> [1097, 3, 1, 1]."""
    sizes: List[int] = []
    for pair in distribution.split():
        size, count = pair.split(":")
        sizes.extend([int(size)] * int(count))
    return sizes


def read_results(path: PathLike) -> Table:
    """The results table of a sweep: ``results.h5``, ``results.csv``, or a sweep's output directory
    (its ``results.h5``, else ``results.csv``, else the finished runs' ``runs/*.json``, so that a
    sweep still in progress can be read from its ``.NAME.partial`` directory)."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"'{path}' does not exist")
    if path.is_dir():
        for name in ("results.h5", "results.csv"):
            if (path / name).is_file():
                return read_results(path / name)
        runs = sorted((path / "runs").glob("*.json"))
        if not runs:
            raise FileNotFoundError(f"'{path}' holds no results.h5, results.csv or runs/*.json")
        return _results_from_run_files(runs)
    if path.suffix == ".h5":
        return _results_from_h5(path)
    if path.suffix == ".csv":
        return _results_from_csv(path)
    if path.suffix == ".json":
        return _results_from_run_files([path])
    raise ValueError(f"'{path}': not a results table (.h5, .csv or a run's .json)")


@dataclass
class EpsilonFit:
    """epsilon(v) = a v + b over a series' first barrages; v_AE = -b/a (physics.md §7; None: no fit)."""

    target: str
    variant: str
    projectile_size: int
    points: int = 0
    a_per_m_s: Optional[float] = None
    a_error_per_m_s: Optional[float] = None
    b: Optional[float] = None
    b_error: Optional[float] = None
    v_AE_m_s: Optional[float] = None
    v_AE_error_m_s: Optional[float] = None
    rows_left_out: int = 0  # barrages ended by max_duration with projectiles that never arrived
    note: str = ""

    @property
    def has_line(self) -> bool:
        return self.a_per_m_s is not None


@dataclass
class CrossoverFit:
    """v_AE(N) = c N^p + d over projectile sizes N (None: no fit)."""

    target: str
    variant: str
    sizes: np.ndarray
    v_AE_m_s: np.ndarray
    c_m_s: Optional[float] = None
    p: Optional[float] = None
    d_m_s: Optional[float] = None
    residual_rms_m_s: Optional[float] = None
    note: str = ""

    @property
    def has_power_law(self) -> bool:
        return self.c_m_s is not None


@dataclass
class Fits:
    epsilon: List[EpsilonFit] = field(default_factory=list)
    crossover: List[CrossoverFit] = field(default_factory=list)

    def epsilon_fit(self, target: str, variant: str, projectile_size: int) -> Optional[EpsilonFit]:
        for f in self.epsilon:
            if (f.target, f.variant, f.projectile_size) == (target, variant, projectile_size):
                return f
        return None


def read_fits(path: PathLike) -> Fits:
    """``fits.json`` of a sweep (or the directory holding it)."""
    path = Path(path)
    if path.is_dir():
        path = path / "fits.json"
    with open(path) as f:
        data = json.load(f)
    fits = Fits()
    for e in data.get("epsilon_vs_velocity", []):
        fits.epsilon.append(EpsilonFit(
            target=e["target"], variant=e["variant"], projectile_size=int(e["projectile_size"]),
            points=int(e.get("points", 0)), a_per_m_s=e.get("a_per_m_s"), a_error_per_m_s=e.get("a_error"),
            b=e.get("b"), b_error=e.get("b_error"), v_AE_m_s=e.get("v_AE_m_s"),
            v_AE_error_m_s=e.get("v_AE_error_m_s"), rows_left_out=int(e.get("rows_left_out", 0)), note=e.get("note", "")))
    for c in data.get("crossover_vs_size", []):
        fits.crossover.append(CrossoverFit(
            target=c["target"], variant=c["variant"], sizes=np.asarray(c["sizes"], dtype=float),
            v_AE_m_s=np.asarray(c["v_AE_m_s"], dtype=float), c_m_s=c.get("c"), p=c.get("p"), d_m_s=c.get("d"),
            residual_rms_m_s=c.get("residual_rms_m_s"), note=c.get("note", "")))
    return fits


@dataclass
class Sweep:
    """An erosion sweep's output directory: its table, its fits (empty while the sweep is unfinished)."""

    directory: Path
    results: Table
    fits: Fits

    @property
    def name(self) -> str:
        return str(self.results["sweep"][0])

    @property
    def protocol(self) -> str:
        return str(self.results["protocol"][0])


def read_sweep(directory: PathLike) -> Sweep:
    directory = Path(directory)
    results = read_results(directory)
    if results.rows == 0:
        raise ValueError(f"'{directory}' holds no finished runs")
    fits = read_fits(directory) if (directory / "fits.json").is_file() else Fits()
    return Sweep(directory, results, fits)


def read_summary(path: PathLike) -> dict:
    """``summary.json`` of ``dustagg run`` or ``dustagg pair`` (or the directory holding it), as written."""
    path = Path(path)
    if path.is_dir():
        path = path / "summary.json"
    with open(path) as f:
        return json.load(f)


def read_accuracy(path: PathLike) -> dict:
    """``accuracy.json`` of ``dustagg_bench_accuracy`` (or the directory holding it), as written."""
    path = Path(path)
    if path.is_dir():
        path = path / "accuracy.json"
    with open(path) as f:
        return json.load(f)


def _attribute(value):
    """An HDF5 attribute as Python: strings decoded, one-element arrays as scalars."""
    if isinstance(value, bytes):
        return value.decode()
    if isinstance(value, np.ndarray) and value.size == 1:
        return value.reshape(()).item()
    return value


def _parameters(f: h5py.File) -> dict:
    return {k: _attribute(v) for k, v in f["parameters"].attrs.items()} if "parameters" in f else {}


# The H5MD particle series dustagg writes, and the names they get here.
_PARTICLE_SERIES = {"position": "position_m", "velocity": "velocity_m_s",
                    "angular_velocity": "angular_velocity_rad_s", "orientation": "orientation"}


@dataclass
class Trajectory:
    """An H5MD trajectory (or sample): per frame the step, the time and every particle's state; the energy
    channels per frame; the run's parameters (``parameters["radius_m"]``, ``["dt_s"]``, ...)."""

    step: np.ndarray                  # [frames]
    time_s: np.ndarray                # [frames]
    position_m: np.ndarray            # [frames, particles, 3]
    velocity_m_s: np.ndarray          # [frames, particles, 3]
    angular_velocity_rad_s: np.ndarray
    orientation: np.ndarray           # [frames, particles, 4] unit quaternions (w, x, y, z)
    energy_J: Dict[str, np.ndarray]   # channel -> [frames]
    parameters: dict

    @property
    def frames(self) -> int:
        return len(self.step)

    @property
    def particles(self) -> int:
        return self.position_m.shape[1]


def _check_h5md(f: h5py.File, path: Path) -> None:
    if "h5md" not in f or "particles/all/position/value" not in f:
        raise ValueError(f"'{path}' is not an H5MD file of dustagg (no h5md group or particles/all/position)")


def _frames(dataset: h5py.Dataset, pick: Optional[np.ndarray]) -> np.ndarray:
    """The picked frames of a time series, read one by one (a trajectory can be far larger than memory)."""
    if pick is None:
        return dataset[()]
    return np.stack([dataset[int(k)] for k in pick]) if len(pick) else np.empty((0,) + dataset.shape[1:])


def read_trajectory(path: PathLike, frames: Union[None, int, slice, Sequence[int]] = None) -> Trajectory:
    """A trajectory; ``frames`` picks some (an index, a slice or a list; negative indices from the end)."""
    path = Path(path)
    with h5py.File(path, "r") as f:
        _check_h5md(f, path)
        count = f["particles/all/position/step"].shape[0]
        pick = None
        if isinstance(frames, slice):
            pick = np.arange(count)[frames]
        elif frames is not None:
            pick = np.atleast_1d(np.asarray(frames, dtype=np.int64))
            if np.any((pick >= count) | (pick < -count)):
                raise IndexError(f"'{path}' has {count} frames; asked for frames {pick.tolist()}")
            pick = pick % count
        series = {key: _frames(f[f"particles/all/{name}/value"], pick) for name, key in _PARTICLE_SERIES.items()}
        energy = {}
        if "observables/energy" in f:
            for channel, group in f["observables/energy"].items():
                energy[channel] = _frames(group["value"], pick)
        return Trajectory(step=_frames(f["particles/all/position/step"], pick),
                          time_s=_frames(f["particles/all/position/time"], pick), energy_J=energy,
                          parameters=_parameters(f), **series)


@dataclass
class Sample:
    """One frame of a sample or trajectory file: what ``dustagg analyze`` and ``[sample] file`` read."""

    kind: str
    seed: int
    position_m: np.ndarray            # [particles, 3]
    radius_m: Optional[float]
    floor_y_m: Optional[float]        # cakes: the bottom wall's plane y = floor_y_m (normal +y)
    parameters: dict

    @property
    def particles(self) -> int:
        return len(self.position_m)


def read_sample(path: PathLike, frame: int = -1) -> Sample:
    """Frame ``frame`` (default: the last, as ``dustagg analyze``) of a sample or trajectory file."""
    path = Path(path)
    with h5py.File(path, "r") as f:
        _check_h5md(f, path)
        values = f["particles/all/position/value"]
        if values.shape[0] == 0:
            raise ValueError(f"'{path}' holds no frames")
        parameters = _parameters(f)
        return Sample(kind=str(parameters.get("kind", "loaded")), seed=int(parameters.get("seed", 0)),
                      position_m=values[frame], radius_m=parameters.get("radius_m"),
                      floor_y_m=parameters.get("floor_y_m"), parameters=parameters)
