"""Figures (matplotlib, loaded only when a figure is drawn)."""

from hydroarm.viz.plots import plot_joint_trajectories, save_figure

__all__ = ["plot_joint_trajectories", "save_figure"]
