"""Figures of a campaign: mean curves with their band, and the peaks of every realization.

``mean_curves.png``: one panel per model, the mean curve of each case (at equal arc
length, :mod:`beamparticle.campaigns.curves`) with a band of one standard deviation of
the force, drawn where at least half of the case's curves still run. ``peaks.png``: one
panel per model, the peak force of every realization of each case (dots) and their
mean with its 95 % interval. ``statistics_vs_time.png`` (studies that write statistics
against time, the surface cracking test): one panel per statistic, the mean of each case
x model at each output time with its 95 % interval as a band.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from beamparticle.campaigns.aggregate import CampaignStatistics
from beamparticle.io.figures import new_figure, save_figure

__all__ = ["plot_mean_curves", "plot_peaks", "plot_time_statistics"]


def _panels(statistics: CampaignStatistics, height: float):
    models = statistics.models
    figure, axes = new_figure(6.4, height * len(models), nrows=len(models), squeeze=False)
    return figure, dict(zip(models, axes[:, 0], strict=True))


def plot_mean_curves(statistics: CampaignStatistics, path: Path) -> Path:
    """Draw ``mean_curves.png`` (mm, kN) into `path`."""
    figure, panels = _panels(statistics, 3.6)
    for row in statistics.rows:
        axes, curve = panels[row.model], row.mean_curve
        shown = curve.count >= max(1, (row.n + 1) // 2)
        if not shown.any():
            continue
        u = curve.displacement_mean[shown] * 1e3
        F = curve.force_mean[shown] / 1e3
        (line,) = axes.plot(u, F, lw=1.4, label=f"{row.case} (n = {row.n})")
        spread = np.nan_to_num(curve.force_std[shown]) / 1e3
        if spread.any():
            axes.fill(
                np.concatenate([u, u[::-1]]),
                np.concatenate([F + spread, (F - spread)[::-1]]),
                color=line.get_color(),
                alpha=0.2,
                lw=0,
            )
    for model, axes in panels.items():
        axes.set_title(f"{model}: mean curves at equal arc length, band +- 1 std")
        axes.set_xlabel("mid-span displacement (mm)")
        axes.set_ylabel("force (kN)")
        axes.grid(alpha=0.3)
        if axes.lines:
            axes.legend(fontsize=8)
    figure.tight_layout()
    return save_figure(figure, path)


def plot_peaks(statistics: CampaignStatistics, path: Path) -> Path:
    """Draw ``peaks.png`` (kN) into `path`."""
    figure, panels = _panels(statistics, 3.0)
    cases = statistics.cases
    for row in statistics.rows:
        axes, x = panels[row.model], cases.index(row.case)
        peaks = np.array([f.peak_force for f in row.figures]) / 1e3
        axes.plot(np.full(peaks.size, x), peaks, "o", color="0.55", ms=4)
        value = row.estimate("peak_force")
        if value.n:
            low, high = value.interval_or_value()
            axes.errorbar(
                [x],
                [value.mean / 1e3],
                yerr=[[(value.mean - low) / 1e3], [(high - value.mean) / 1e3]],
                fmt="s",
                color="#c0392b",
                capsize=4,
            )
    for model, axes in panels.items():
        axes.set_xticks(range(len(cases)), cases)
        axes.set_xlim(-0.5, len(cases) - 0.5)
        axes.set_ylabel("peak force (kN)")
        axes.set_title(f"{model}: peak of each realization, mean and 95 % interval")
        axes.grid(alpha=0.3, axis="y")
    figure.tight_layout()
    return save_figure(figure, path)


def plot_time_statistics(statistics: CampaignStatistics, path: Path) -> Path:
    """Draw ``statistics_vs_time.png`` (time in days) into `path`: some case must have
    statistics against time."""
    rows = [row for row in statistics.rows if row.time_statistics is not None]
    names = list(dict.fromkeys(n for row in rows for n in row.time_statistics.estimates))
    columns = 2 if len(names) > 1 else 1
    lines = -(-len(names) // columns)
    figure, axes = new_figure(
        5.2 * columns, 2.8 * lines, nrows=lines, ncols=columns, squeeze=False
    )
    panels = dict(zip(names, axes.ravel(), strict=False))
    label_model = len(statistics.models) > 1
    for row in rows:
        series = row.time_statistics
        days = series.time / 86400.0
        label = f"{row.case} ({row.model})" if label_model else row.case
        for name, estimates in series.estimates.items():
            mean = np.array([e.mean for e in estimates])
            low = np.array([e.interval_or_value()[0] for e in estimates])
            high = np.array([e.interval_or_value()[1] for e in estimates])
            (line,) = panels[name].plot(days, mean, "o-", ms=3, lw=1.2, label=label)
            shown = np.isfinite(low) & np.isfinite(high)
            if shown.any():
                panels[name].fill_between(
                    days[shown], low[shown], high[shown], color=line.get_color(), alpha=0.2, lw=0
                )
    for name, panel in panels.items():
        panel.set_title(name, fontsize=9)
        panel.set_xlabel("drying time (days)")
        panel.grid(alpha=0.3)
    first = panels[names[0]]
    if first.lines:
        first.legend(fontsize=7)
    for panel in axes.ravel()[len(names) :]:
        panel.set_visible(False)
    figure.suptitle("means over the realizations, band: 95 % interval", fontsize=10)
    figure.tight_layout()
    return save_figure(figure, path)
