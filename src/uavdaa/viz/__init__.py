"""Figures and the HTML report."""
from uavdaa.viz.figures import plot_run

__all__ = ["plot_run"]
