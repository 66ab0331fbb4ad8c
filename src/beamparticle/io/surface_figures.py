"""Figures of a surface cracking run: crack patterns, skin shrinkage, statistics in time."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from beamparticle.io.figures import new_figure, pyplot, save_figure

__all__ = [
    "plot_crack_segments",
    "plot_skin_shrinkage",
    "plot_skin_profiles",
    "plot_statistics_vs_time",
]

DAY = 86400.0


def plot_crack_segments(
    segments: np.ndarray, extent, path: str | Path, *, title: str, width: float = 6.0
) -> Path:
    """Draw the crack `segments` ((n, 2, 2), m) of a patch of `extent` (xmin, ymin, xmax,
    ymax; m), in mm."""
    from matplotlib.collections import LineCollection

    xmin, ymin, xmax, ymax = extent
    aspect = (ymax - ymin) / (xmax - xmin)
    figure, axes = new_figure(width, max(1.5, width * aspect))
    axes.add_collection(LineCollection(np.asarray(segments) * 1e3, colors="k", linewidths=0.6))
    axes.set_xlim(xmin * 1e3, xmax * 1e3)
    axes.set_ylim(ymin * 1e3, ymax * 1e3)
    axes.set_aspect("equal")
    axes.set_xlabel("x (mm)")
    axes.set_ylabel("y (mm)")
    axes.set_title(title)
    return save_figure(figure, path)


def plot_skin_shrinkage(columns: dict, path: str | Path) -> Path:
    """Plot the skin, substrate and relative shrinkage strains against time (days)."""
    figure, axes = new_figure()
    days = np.asarray(columns["time_s"]) / DAY
    for key, label in (
        ("skin_strain", "skin (mean over its depth)"),
        ("substrate_strain", "substrate beneath it"),
        ("relative_strain", "skin - substrate (drives the lattice)"),
    ):
        axes.plot(days, np.asarray(columns[key]) * 1e6, label=label)
    axes.set_xscale("symlog", linthresh=1.0)
    axes.set_xlabel("drying time (days)")
    axes.set_ylabel("shrinkage strain (µm/m)")
    axes.legend()
    return save_figure(figure, path)


def plot_skin_profiles(field, names, times, path: str | Path) -> Path:
    """Plot the skin's shrinkage relative to its substrate across the patch at `times`
    (s): one panel per section of `names` of `field`
    (:class:`~beamparticle.coupling.skin.InPlaneSkinShrinkage`)."""
    figure, panels = new_figure(5.0 * len(names), 3.6, ncols=len(names))
    panels = np.atleast_1d(panels)
    for axes, name in zip(panels, names, strict=True):
        for time in times:
            positions, strain = field.along(name, time)
            axes.plot(positions * 1e3, strain * 1e6, label=f"{time / DAY:g} d")
        axes.set_xlabel(("x" if name == "across_x" else "y") + " across the patch (mm)")
        axes.set_ylabel("skin - substrate (µm/m)")
        axes.set_title(f"{name.replace('_', ' ')}, far from the other edges")
        axes.legend(fontsize="small")
    figure.tight_layout()
    return save_figure(figure, path)


def plot_statistics_vs_time(columns: dict, path: str | Path) -> Path:
    """Plot the crack statistics of the output times against drying time (days)."""
    panels = (
        ("crack_length_per_area_m_per_m2", "crack length / area (1/m)"),
        ("n_regions", "closed cells"),
        ("mean_equivalent_radius_m", "mean equivalent radius (mm)"),
        ("weibull_shape", "Weibull shape"),
    )
    plt = pyplot()
    figure, axes = plt.subplots(2, 2, figsize=(8.0, 6.0), layout="constrained")
    days = np.asarray(columns["time_s"]) / DAY
    for ax, (key, label) in zip(axes.ravel(), panels, strict=True):
        values = np.asarray(columns[key], dtype=float)
        if key.endswith("_m"):
            values = values * 1e3
        ax.plot(days, values, "o-")
        ax.set_xlabel("drying time (days)")
        ax.set_ylabel(label)
    return save_figure(figure, path)
