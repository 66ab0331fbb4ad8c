"""Statistics of each case x model over its realizations, in a fixed order.

:func:`aggregate` reads the realizations of every case and model (cases in the order
of the campaign file, then models, then seeds in increasing order) into
:class:`CaseStatistics`: the figures of each realization, their estimates
(:mod:`beamparticle.campaigns.statistics`), the per-seed ratio to the reference case of
the same model, the mean curve (:func:`~beamparticle.campaigns.curves.mean_curve`), the
means of the drying-crack statistics and, for a study that writes statistics against
time, their estimates at each output time. The order is fixed and every sum is exact
(``math.fsum``), so the same realizations give the same bits whatever ran them.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from beamparticle.campaigns.curves import MeanCurve, mean_curve
from beamparticle.campaigns.quantities import RealizationFigures, read_realization
from beamparticle.campaigns.realization import RealizationOutcome
from beamparticle.campaigns.statistics import Estimate, estimate, paired_ratio

__all__ = ["CaseStatistics", "CampaignStatistics", "TimeEstimates", "aggregate"]


@dataclass(frozen=True)
class TimeEstimates:
    """The statistics against time of a case: their estimates at each output time.

    Attributes
    ----------
    time : numpy.ndarray
        The output times (s) of any realization, increasing.
    estimates : dict
        Statistic -> one :class:`~beamparticle.campaigns.statistics.Estimate` per time,
        over the realizations with a finite value at that time.
    """

    time: np.ndarray
    estimates: dict[str, tuple[Estimate, ...]]


@dataclass(frozen=True)
class CaseStatistics:
    """The realizations of one case and one model, and what they give.

    Attributes
    ----------
    case, model : str
        The case and the model.
    figures : tuple of RealizationFigures
        The successful realizations, by increasing seed.
    failed_seeds : tuple of int
        The seeds that failed.
    """

    case: str
    model: str
    figures: tuple[RealizationFigures, ...]
    failed_seeds: tuple[int, ...] = ()

    @property
    def n(self) -> int:
        """Number of successful realizations."""
        return len(self.figures)

    def values(self, quantity: str) -> dict[int, float]:
        """Seed -> value of `quantity` (a name of ``QUANTITIES``) of each realization."""
        return {f.seed: f.value(quantity) for f in self.figures}

    def estimate(self, quantity: str) -> Estimate:
        """Mean, standard deviation and 95 % interval of `quantity`."""
        return estimate([f.value(quantity) for f in self.figures])

    def ratio(self, quantity: str, other: CaseStatistics) -> Estimate:
        """The per-seed ratio of `quantity` to that of `other` (seeds in both)."""
        return paired_ratio(self.values(quantity), other.values(quantity))

    @cached_property
    def mean_curve(self) -> MeanCurve:
        """The mean force-displacement curve at equal arc length."""
        return mean_curve([f.curve for f in self.figures])

    @property
    def stop_reasons(self) -> str:
        """``reason:count`` of the realizations, by decreasing count then name."""
        counts = Counter(f.stop_reason for f in self.figures)
        return ";".join(f"{r}:{c}" for r, c in sorted(counts.items(), key=lambda i: (-i[1], i[0])))

    def drying_crack_means(self) -> dict[str, float]:
        """Mean over the realizations of each drying-crack statistic (finite values)."""
        names = list(dict.fromkeys(k for f in self.figures for k in f.drying_cracks))
        means = {}
        for name in names:
            values = [f.drying_cracks.get(name, math.nan) for f in self.figures]
            finite = [v for v in values if math.isfinite(v)]
            means[name] = math.fsum(finite) / len(finite) if finite else math.nan
        return means

    @cached_property
    def time_statistics(self) -> TimeEstimates | None:
        """The estimates of the statistics against time (None if no run has any)."""
        series = [f.time_statistics for f in self.figures if f.time_statistics is not None]
        names = list(dict.fromkeys(name for s in series for name in s.values))
        if not names:
            return None
        times = np.unique(np.concatenate([s.time for s in series]))
        estimates = {}
        for name in names:
            per_time = []
            for time in times:
                values = [
                    s.values[name][s.time == time][0]
                    for s in series
                    if name in s.values and np.any(s.time == time)
                ]
                per_time.append(estimate(values))
            estimates[name] = tuple(per_time)
        return TimeEstimates(times, estimates)

    @property
    def first_seed(self) -> int | None:
        """The smallest successful seed (None if none succeeded)."""
        return self.figures[0].seed if self.figures else None


@dataclass(frozen=True)
class CampaignStatistics:
    """The statistics of every case x model, in file order, and the reference case."""

    rows: tuple[CaseStatistics, ...]
    reference_case: str

    def get(self, case: str, model: str) -> CaseStatistics:
        """The statistics of `case` and `model`."""
        return next(r for r in self.rows if r.case == case and r.model == model)

    def ratio_to_reference(self, row: CaseStatistics, quantity: str) -> Estimate:
        """The per-seed ratio of `quantity` of `row` to the reference case's."""
        return row.ratio(quantity, self.get(self.reference_case, row.model))

    def drying_crack_names(self) -> list[str]:
        """Every drying-crack statistic of any row, in first-seen order."""
        return list(dict.fromkeys(k for row in self.rows for k in row.drying_crack_means()))

    @property
    def models(self) -> list[str]:
        return list(dict.fromkeys(r.model for r in self.rows))

    @property
    def cases(self) -> list[str]:
        return list(dict.fromkeys(r.case for r in self.rows))


def aggregate(
    groups: list[tuple[str, str, list[RealizationOutcome]]], reference_case: str
) -> CampaignStatistics:
    """Return the statistics of `groups`: ``(case, model, outcomes)`` in file order."""
    rows = []
    for case, model, outcomes in groups:
        ordered = sorted(outcomes, key=lambda o: o.realization.seed)
        figures = tuple(
            read_realization(o.realization.directory, o.realization.seed)
            for o in ordered
            if o.status != "failed"
        )
        failed = tuple(o.realization.seed for o in ordered if o.status == "failed")
        rows.append(CaseStatistics(case, model, figures, failed))
    return CampaignStatistics(tuple(rows), reference_case)
