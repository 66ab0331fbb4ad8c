"""Figures of a drying result: humidity maps, profiles across the height, mass loss."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from beamparticle.drying.result import DryingResult
from beamparticle.io.figures import new_figure, save_figure

__all__ = ["plot_humidity_maps", "plot_humidity_profiles", "plot_mass_loss", "save_figures"]

DAY = 86400.0


def _days(time: float) -> str:
    return f"{time / DAY:.3g} d"


def plot_humidity_maps(result: DryingResult, path: str | Path) -> Path:
    """Write maps of the relative humidity over the section at each output time."""
    mesh = result.mesh
    n = len(result.times)
    aspect = mesh.height / mesh.length
    # a panel as tall as the section's aspect says, within 1.2-4 inches (a thin column
    # through the depth of a skin would otherwise ask for a figure metres high)
    panel = min(max(1.2, 7.0 * aspect * 1.6), 4.0)
    figure, axes = new_figure(7.0, panel * n, nrows=n, squeeze=False)
    # the nodal field on the tensor grid, drawn cell by cell
    shape = (len(mesh.x), len(mesh.y))
    order = np.lexsort((mesh.mesh.p[1], mesh.mesh.p[0]))
    image = None
    low, high = sorted([result.ambient_relative_humidity, result.initial_relative_humidity])
    if low == high:
        low, high = low - 0.01, high + 0.01
    for axis, time in zip(axes[:, 0], result.times, strict=True):
        humidity = result.nodal_field("relative_humidity", time)[order].reshape(shape)
        image = axis.pcolormesh(
            mesh.x, mesh.y, humidity.T, shading="gouraud", vmin=low, vmax=high, cmap="viridis"
        )
        axis.set_aspect("equal")
        axis.set_title(f"t = {_days(time)}", fontsize=9)
        axis.set_ylabel("y (m)")
    axes[-1, 0].set_xlabel("x (m)")
    figure.colorbar(image, ax=axes[:, 0], label="relative humidity (-)", shrink=0.8)
    return save_figure(figure, path)


def plot_humidity_profiles(result: DryingResult, path: str | Path) -> Path:
    """Write the humidity across the height at mid-length at each output time."""
    figure, axis = new_figure()
    for time in result.times:
        axis.plot(result.profile("relative_humidity", time), result.mesh.y, label=_days(time))
    axis.axvline(result.ambient_relative_humidity, color="grey", lw=0.8, ls=":")
    axis.set_xlabel("relative humidity (-)")
    axis.set_ylabel("y (m)")
    axis.set_xlim(0.0, 1.0)
    axis.legend(title="drying time", fontsize=8)
    return save_figure(figure, path)


def plot_mass_loss(result: DryingResult, path: str | Path) -> Path:
    """Write the mass loss per unit volume against the square root of time (days^0.5)."""
    figure, axis = new_figure()
    axis.plot(np.sqrt(result.step_times / DAY), result.step_mass_loss, label="every step")
    axis.plot(np.sqrt(result.times / DAY), result.mass_loss, "o", label="output times")
    axis.set_xlabel("sqrt(time) (day^0.5)")
    axis.set_ylabel("mass loss (kg/m^3)")
    axis.legend()
    return save_figure(figure, path)


def save_figures(result: DryingResult, directory: str | Path) -> list[Path]:
    """Write the three figures into `directory`; return their paths."""
    directory = Path(directory)
    return [
        plot_humidity_maps(result, directory / "humidity_maps.png"),
        plot_humidity_profiles(result, directory / "humidity_profiles.png"),
        plot_mass_loss(result, directory / "mass_loss.png"),
    ]
