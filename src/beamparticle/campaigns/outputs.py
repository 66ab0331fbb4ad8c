"""The aggregated outputs of a campaign: tables, crack patterns and ``summary.json``.

Written into ``OUT/`` after the realizations, each file through a temporary file
renamed over it (a campaign killed while writing leaves the earlier version):

``cases.csv``
    one row per case x model in file order: ``n``, ``n_failed``, then for each of
    ``peak_force`` (N), ``displacement_at_peak`` (m), ``work`` (J, to the end of the
    curve) and ``ductility`` (-, work to the end / work to the peak): ``<q>_mean``,
    ``<q>_std``, ``<q>_low``, ``<q>_high`` (95 % t interval of the mean), with the unit
    as suffix (``peak_force_mean_N``), and ``<q>_ratio``, ``<q>_ratio_low``,
    ``<q>_ratio_high`` (the mean of the per-seed ratios to the reference case of the
    same model, with its 95 % t interval); the mean of every drying-crack statistic
    (``drying_cracks_<face>_<statistic>_mean``); ``stop_reasons`` (``reason:count``);
    ``reference_case``.
``mean_curves.csv``
    the mean curve of each case x model at equal arc length
    (:mod:`beamparticle.campaigns.curves`): ``case``, ``model``, ``arc_length``,
    ``count``, ``displacement_mean_m``, ``displacement_std_m``, ``force_mean_N``,
    ``force_std_N``.
``failures.csv``
    ``case``, ``model``, ``seed``, ``error`` of every failed realization.
``statistics_vs_time.csv``
    only for studies that write statistics against time (the surface cracking test):
    one row per case x model x output time x statistic, ``case``, ``model``,
    ``time_s``, ``statistic`` (a column of the runs' ``statistics_vs_time.csv``),
    ``n``, ``mean``, ``std``, ``low``, ``high`` (95 % t interval of the mean, over the
    realizations with a finite value at that time).
``patterns/<case>-<model>.png``
    the crack pattern (lattice) or damage map (continuum) of the first successful seed.
``summary.json``
    the key results: the estimates of every case x model, the calibration.
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np

from beamparticle.campaigns.aggregate import CampaignStatistics, CaseStatistics
from beamparticle.campaigns.calibration import ModelCalibration
from beamparticle.campaigns.plan import case_group
from beamparticle.campaigns.quantities import QUANTITIES
from beamparticle.campaigns.realization import RealizationOutcome
from beamparticle.campaigns.statistics import Estimate
from beamparticle.io.rundir import write_atomically
from beamparticle.io.summary import write_json
from beamparticle.io.tables import write_csv

__all__ = [
    "case_columns",
    "curve_columns",
    "time_statistics_columns",
    "write_tables",
    "write_patterns",
    "summary_data",
    "PATTERN_FIGURES",
]

#: the figure of a run shown as its crack pattern, the first that exists
PATTERN_FIGURES = ("crack_pattern.png", "damage.png")


def _suffix(unit: str) -> str:
    return "" if unit == "-" else f"_{unit}"


def case_columns(statistics: CampaignStatistics) -> dict[str, np.ndarray]:
    """The columns of ``cases.csv``: one row per case x model, in file order."""
    columns: dict[str, list] = {"case": [], "model": [], "n": [], "n_failed": []}
    crack_names = statistics.drying_crack_names()
    for row in statistics.rows:
        columns["case"].append(row.case)
        columns["model"].append(row.model)
        columns["n"].append(row.n)
        columns["n_failed"].append(len(row.failed_seeds))
        for name, quantity in QUANTITIES.items():
            unit = _suffix(quantity.unit)
            value = row.estimate(name)
            ratio = statistics.ratio_to_reference(row, name)
            for label, number in (
                (f"{name}_mean{unit}", value.mean),
                (f"{name}_std{unit}", value.std),
                (f"{name}_low{unit}", value.low),
                (f"{name}_high{unit}", value.high),
                (f"{name}_ratio", ratio.mean),
                (f"{name}_ratio_low", ratio.low),
                (f"{name}_ratio_high", ratio.high),
            ):
                columns.setdefault(label, []).append(number)
        means = row.drying_crack_means()
        for name in crack_names:
            columns.setdefault(f"{name}_mean", []).append(means.get(name, math.nan))
        columns.setdefault("stop_reasons", []).append(row.stop_reasons)
        columns.setdefault("reference_case", []).append(statistics.reference_case)
    return {name: np.asarray(values, dtype=object) for name, values in columns.items()}


def curve_columns(statistics: CampaignStatistics) -> dict[str, np.ndarray]:
    """The columns of ``mean_curves.csv``: the mean curve of each case x model."""
    columns: dict[str, list] = {
        name: []
        for name in (
            "case",
            "model",
            "arc_length",
            "count",
            "displacement_mean_m",
            "displacement_std_m",
            "force_mean_N",
            "force_std_N",
        )
    }
    for row in statistics.rows:
        curve = row.mean_curve
        size = curve.arc_length.size
        columns["case"] += [row.case] * size
        columns["model"] += [row.model] * size
        columns["arc_length"] += curve.arc_length.tolist()
        columns["count"] += curve.count.tolist()
        columns["displacement_mean_m"] += curve.displacement_mean.tolist()
        columns["displacement_std_m"] += curve.displacement_std.tolist()
        columns["force_mean_N"] += curve.force_mean.tolist()
        columns["force_std_N"] += curve.force_std.tolist()
    return {name: np.asarray(values, dtype=object) for name, values in columns.items()}


def time_statistics_columns(statistics: CampaignStatistics) -> dict[str, np.ndarray] | None:
    """The columns of ``statistics_vs_time.csv`` (None if no case has any)."""
    names = ("case", "model", "time_s", "statistic", "n", "mean", "std", "low", "high")
    columns: dict[str, list] = {name: [] for name in names}
    for row in statistics.rows:
        series = row.time_statistics
        if series is None:
            continue
        for k, time in enumerate(series.time):
            for statistic, estimates in series.estimates.items():
                value = estimates[k]
                columns["case"].append(row.case)
                columns["model"].append(row.model)
                columns["time_s"].append(float(time))
                columns["statistic"].append(statistic)
                for name in ("n", "mean", "std", "low", "high"):
                    columns[name].append(getattr(value, name))
    if not columns["case"]:
        return None
    return {name: np.asarray(values, dtype=object) for name, values in columns.items()}


def failure_columns(failures: list[RealizationOutcome]) -> dict[str, np.ndarray]:
    """The columns of ``failures.csv``, in the order of the cases and seeds."""
    return {
        "case": np.asarray([f.realization.case for f in failures], dtype=object),
        "model": np.asarray([f.realization.model for f in failures], dtype=object),
        "seed": np.asarray([f.realization.seed for f in failures], dtype=object),
        "error": np.asarray([f.error for f in failures], dtype=object),
    }


def write_tables(
    out: Path, statistics: CampaignStatistics, failures: list[RealizationOutcome]
) -> None:
    """Write ``cases.csv``, ``mean_curves.csv``, ``failures.csv`` and, if any case has
    statistics against time, ``statistics_vs_time.csv`` into `out`."""
    tables = [
        ("cases.csv", case_columns(statistics)),
        ("mean_curves.csv", curve_columns(statistics)),
        ("failures.csv", failure_columns(failures)),
    ]
    over_time = time_statistics_columns(statistics)
    if over_time is not None:
        tables.append(("statistics_vs_time.csv", over_time))
    for name, columns in tables:
        write_atomically(out / name, lambda path, columns=columns: write_csv(path, columns))


def write_patterns(out: Path, statistics: CampaignStatistics) -> list[Path]:
    """Copy the crack pattern of the first successful seed of each case x model."""
    written = []
    folder = out / "patterns"
    folder.mkdir(exist_ok=True)
    for row in statistics.rows:
        if row.first_seed is None:
            continue
        run = out / case_group(row.case, row.model) / f"seed-{row.first_seed}"
        source = next((run / n for n in PATTERN_FIGURES if (run / n).exists()), None)
        if source is not None:
            target = folder / f"{row.case}-{row.model}.png"
            written.append(
                write_atomically(target, lambda path, s=source: shutil.copyfile(s, path))
            )
    return written


def _estimate_data(value: Estimate) -> dict:
    return {
        "n": value.n,
        "mean": value.mean,
        "std": value.std,
        "low": value.low,
        "high": value.high,
    }


def _row_data(statistics: CampaignStatistics, row: CaseStatistics) -> dict:
    data = {"case": row.case, "model": row.model, "n": row.n, "failed_seeds": row.failed_seeds}
    for name in QUANTITIES:
        data[name] = _estimate_data(row.estimate(name))
        data[f"{name}_ratio"] = _estimate_data(statistics.ratio_to_reference(row, name))
    data["stop_reasons"] = row.stop_reasons
    data["drying_cracks"] = row.drying_crack_means()
    return data


def summary_data(
    statistics: CampaignStatistics,
    calibrations: tuple[ModelCalibration, ...],
    *,
    source: str,
    quick: bool,
    seeds: dict[str, list[int]],
) -> dict:
    """The content of the campaign's ``summary.json`` (deterministic: no wall time)."""
    return {
        "campaign": source,
        "quick": quick,
        "reference_case": statistics.reference_case,
        "seeds": seeds,
        "units": {name: q.unit for name, q in QUANTITIES.items()},
        "cases": [_row_data(statistics, row) for row in statistics.rows],
        "calibration": [
            {
                "model": c.model,
                "converged": c.converged,
                "evaluations": len(c.evaluations),
                "quick_evaluations": len(c.coarse.evaluations) if c.coarse else 0,
                "best_evaluation": c.best,
                "values": c.updates,
                "targets": dict(zip(c.targets, c.target_values, strict=True)),
                "means": dict(zip(c.targets, c.calibrated.means, strict=True)),
                "tolerance": c.tolerance,
            }
            for c in calibrations
        ],
    }


def write_summary(out: Path, data: dict) -> Path:
    """Write ``summary.json`` into `out`."""
    return write_atomically(out / "summary.json", lambda path: write_json(path, data))
