"""Readers and figures for the outputs of dustagg, the dust-aggregate collision simulator.

>>> import dustagg
>>> sweep = dustagg.read_sweep("calibration-erosion")
>>> fig = dustagg.figures.epsilon_vs_velocity(sweep)
>>> dustagg.figures.save_figure(fig, "figures", "epsilon_vs_velocity")
"""
from . import figures
from .readers import (CrossoverFit, EpsilonFit, Fits, Sample, Sweep, Table, Trajectory, fragment_sizes, read_accuracy,
                      read_fits, read_results, read_sample, read_summary, read_sweep, read_trajectory)

__version__ = "0.1.0"
__all__ = ["figures", "CrossoverFit", "EpsilonFit", "Fits", "Sample", "Sweep", "Table", "Trajectory", "fragment_sizes",
           "read_accuracy", "read_fits", "read_results", "read_sample", "read_summary", "read_sweep", "read_trajectory"]
