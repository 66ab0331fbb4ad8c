"""The figures a campaign reads from each realization, by name.

A realization is one ordinary study run; :class:`RealizationFigures` holds what the
aggregation, the calibration and the report use of it: the peak force and the
displacement at the peak (from the study's summary), the work to the end of the curve
and the ductility (from its ``force_displacement.csv``), the stop reason and the
drying-crack statistics of the bending diagnostics, and the statistics against time of
a study that writes them (``statistics_vs_time.csv``). :data:`QUANTITIES` names the
figures a campaign file may refer to (calibration targets, report statements), with
their units.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from beamparticle.campaigns.curves import Curve
from beamparticle.io.tables import read_csv

__all__ = [
    "Quantity",
    "QUANTITIES",
    "RealizationFigures",
    "TimeSeries",
    "TIME_STATISTICS_FILE",
    "read_realization",
]


@dataclass(frozen=True)
class Quantity:
    """A figure of a realization: its name in campaign files, unit and label."""

    name: str
    unit: str
    label: str


#: the figures by name (calibration targets and report statements use these names)
QUANTITIES: dict[str, Quantity] = {
    "peak_force": Quantity("peak_force", "N", "peak force"),
    "displacement_at_peak": Quantity("displacement_at_peak", "m", "displacement at peak"),
    "work": Quantity("work", "J", "work to the end of the curve"),
    "ductility": Quantity("ductility", "-", "work to the end / work to the peak"),
}

#: summary key prefix of the drying-crack statistics of the bending studies
DRYING_CRACKS_PREFIX = "drying_cracks_"

#: the table of statistics against time a study may write (the surface cracking test),
#: and its column of times (s)
TIME_STATISTICS_FILE = "statistics_vs_time.csv"
TIME_COLUMN = "time_s"


@dataclass(frozen=True)
class TimeSeries:
    """Statistics of a run at its output times.

    Attributes
    ----------
    time : numpy.ndarray
        The output times (s).
    values : dict
        Column name of ``statistics_vs_time.csv`` -> its values (one per time), in the
        order of the file.
    """

    time: np.ndarray
    values: dict[str, np.ndarray]


@dataclass(frozen=True)
class RealizationFigures:
    """What a campaign keeps of one realization (SI units).

    Attributes
    ----------
    seed : int
        The realization's seed.
    peak_force : float
        ``peak_force_N`` of the study's summary (N).
    displacement_at_peak : float
        ``displacement_at_peak_m`` of the summary (m).
    work : float
        Work to the end of the curve (J), trapezoids of ``force_displacement.csv``.
    ductility : float
        Work to the end over work to the peak (-): 1 for a test that breaks at its
        peak, larger the more it softens (nan if the work to the peak is 0).
    stop_reason : str
        ``stop_reason`` of the summary ("" if absent).
    curve : Curve
        The force-displacement curve.
    drying_cracks : dict
        The summary's ``drying_cracks_<face>_<statistic>`` values (empty without drying).
    time_statistics : TimeSeries or None
        Its ``statistics_vs_time.csv`` (None if the study writes none).
    """

    seed: int
    peak_force: float
    displacement_at_peak: float
    work: float
    ductility: float
    stop_reason: str
    curve: Curve
    drying_cracks: dict[str, float] = field(default_factory=dict)
    time_statistics: TimeSeries | None = None

    def value(self, quantity: str) -> float:
        """Return the figure named `quantity` (a key of :data:`QUANTITIES`)."""
        if quantity not in QUANTITIES:
            raise ValueError(f"quantity: expected one of {sorted(QUANTITIES)}, got {quantity!r}")
        return float(getattr(self, quantity))


def _number(value) -> float:
    return float(value) if isinstance(value, (int, float)) else math.nan


def _read_curve(path: Path) -> Curve:
    """The curve of ``force_displacement.csv`` (empty if the study writes none)."""
    if not path.exists():
        return Curve(np.empty(0), np.empty(0))
    table = read_csv(path)
    return Curve(np.asarray(table["displacement_m"], float), np.asarray(table["force_N"], float))


def _read_time_statistics(path: Path) -> TimeSeries | None:
    if not path.exists():
        return None
    table = read_csv(path)
    time = np.asarray(table.pop(TIME_COLUMN), float)
    return TimeSeries(time, {name: np.asarray(column, float) for name, column in table.items()})


def read_realization(directory: str | Path, seed: int) -> RealizationFigures:
    """Return the figures of the run directory `directory` (its summary and curve)."""
    directory = Path(directory)
    summary = json.loads((directory / "summary.json").read_text(encoding="utf-8"))
    results = summary["results"]
    curve = _read_curve(directory / "force_displacement.csv")
    work, to_peak = curve.work(), curve.work_to_peak()
    return RealizationFigures(
        seed=seed,
        peak_force=_number(results.get("peak_force_N")),
        displacement_at_peak=_number(results.get("displacement_at_peak_m")),
        work=work if curve.force.size else math.nan,
        ductility=work / to_peak if to_peak > 0 else math.nan,
        stop_reason=str(results.get("stop_reason", "")),
        curve=curve,
        drying_cracks={
            key: _number(value)
            for key, value in results.items()
            if key.startswith(DRYING_CRACKS_PREFIX)
        },
        time_statistics=_read_time_statistics(directory / TIME_STATISTICS_FILE),
    )
