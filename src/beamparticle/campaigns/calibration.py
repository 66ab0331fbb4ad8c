"""Calibration of the models of a campaign on one case (``[calibration]``).

For each model of ``[calibration.models]`` the keys adjusted for its targets (all the
targets of ``[calibration.targets]`` or some of them; and the keys scaled with them,
whose ratios are kept) are multiplied by factors found by
:class:`~beamparticle.campaigns.secant.SecantSearch` until the mean over the model's
realizations of the calibration case meets each of its targets within the tolerance. Every
evaluation runs the same seeds (common random numbers: the search sees the parameters'
effect, not the meshes' scatter) into ``calibration/<model>/eval-<k>/``, and is one
block of rows of ``calibration.csv``. With ``[calibration] start = "quick"`` the
search of the campaign's ``--quick`` version runs first (into
``calibration/<model>/quick/eval-<k>/``, the rows of level ``quick``), and the full
search starts from its values with its Jacobian. The models are calibrated side by
side, their evaluations in the same batches. The calibrated values are those of the best
evaluation (the one that met the targets, or came closest); the cases then run with
them and nothing else changed.

Which keys and which targets is data of the campaign file, not code: the lattice
scales ``failure.critical_strain`` (with ``failure.critical_rotation``) and
``material.young_modulus``, the Mazars model ``mazars.damage_threshold``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from threading import Event

import numpy as np
from pydantic import ValidationError

from beamparticle.campaigns.executor import RealizationExecutor, cancelled_on_error
from beamparticle.campaigns.plan import CALIBRATION, realizations_of
from beamparticle.campaigns.quantities import read_realization
from beamparticle.campaigns.realization import Realization
from beamparticle.campaigns.resolve import Campaign
from beamparticle.campaigns.schema import Adjustment
from beamparticle.campaigns.secant import SearchPoint, SecantSearch
from beamparticle.errors import ComputationError
from beamparticle.io.tables import write_csv
from beamparticle.sections import format_validation_error

__all__ = ["CalibrationEvaluation", "ModelCalibration", "calibrate", "write_calibration"]


@dataclass(frozen=True)
class CalibrationEvaluation:
    """One evaluation: its point, the adjusted values and the means of the targets."""

    point: SearchPoint
    updates: dict[str, float]
    means: tuple[float, ...]


@dataclass(frozen=True)
class ModelCalibration:
    """The calibration of one model.

    Attributes
    ----------
    model : str
        The model.
    targets : tuple of str
        The target quantities, in the order of the file.
    target_values : tuple of float
        Their values (SI units).
    adjustments : tuple of Adjustment
        The key adjusted for each target.
    evaluations : tuple of CalibrationEvaluation
        Every evaluation, in order.
    best : int
        The number of the best evaluation, whose values the cases run with.
    converged : bool
        Whether the best evaluation meets every target within the tolerance.
    tolerance : float
        The relative tolerance.
    jacobian : numpy.ndarray or None
        The search's last estimate of ``d log(mean / target) / d log(factor)``
        (targets x adjusted keys).
    coarse : ModelCalibration or None
        The calibration of the ``--quick`` version this one started from, if any.
    """

    model: str
    targets: tuple[str, ...]
    target_values: tuple[float, ...]
    adjustments: tuple[Adjustment, ...]
    evaluations: tuple[CalibrationEvaluation, ...]
    best: int
    converged: bool
    tolerance: float
    jacobian: np.ndarray | None = None
    coarse: ModelCalibration | None = None

    @property
    def calibrated(self) -> CalibrationEvaluation:
        """The best evaluation."""
        return self.evaluations[self.best]

    @property
    def updates(self) -> dict[str, float]:
        """The calibrated values of the adjusted keys (dotted study keys)."""
        return dict(self.calibrated.updates)

    def relative_errors(self, evaluation: CalibrationEvaluation) -> tuple[float, ...]:
        """``mean / target - 1`` of each target at `evaluation`."""
        return tuple(
            m / t - 1.0 for m, t in zip(evaluation.means, self.target_values, strict=True)
        )


def _base_value(config, key: str) -> float:
    value = config
    for part in key.split("."):
        value = getattr(value, part)
    return float(value)


def _updates(config, adjustments, factors) -> dict[str, float]:
    """The values of the adjusted keys (and those scaled with them) for `factors`."""
    updates = {}
    for adjustment, factor in zip(adjustments, factors, strict=True):
        for key in (adjustment.key, *adjustment.scaled_with):
            updates[key] = _base_value(config, key) * factor
    return updates


def _mean_targets(outcomes, targets, model: str, point: SearchPoint) -> tuple[float, ...]:
    """The mean of each target over the realizations of one evaluation (seed order)."""
    for outcome in outcomes:
        if outcome.status == "failed":
            raise ComputationError(
                f"calibration of model {model!r}, evaluation {point.evaluation}: "
                f"seed {outcome.realization.seed} failed ({outcome.error}); the calibration "
                "needs every realization (common random numbers)"
            )
    figures = [
        read_realization(o.realization.directory, o.realization.seed)
        for o in sorted(outcomes, key=lambda o: o.realization.seed)
    ]
    return tuple(math.fsum(f.value(t) for f in figures) / len(figures) for t in targets)


#: the level of the evaluations of the search on the --quick version a full one starts from
QUICK_LEVEL = "quick"


def _realizations_at(campaign, out, model, point, updates, level) -> list[Realization]:
    case = campaign.file.calibration.case
    folder = f"{level}/" if level else ""
    group = f"{CALIBRATION}/{model}/{folder}eval-{point.evaluation}"
    try:
        return realizations_of(campaign, out, case, model, group=group, updates=updates)
    except ValidationError as error:
        raise ComputationError(
            f"calibration of model {model!r}, {folder}evaluation {point.evaluation}: "
            + format_validation_error(error, "the values tried are not valid")
        ) from None


class _Stopped(Exception):
    """Another model's calibration failed: this one stops after its batch."""


def _calibrate_model(
    campaign: Campaign,
    out: Path,
    executor: RealizationExecutor,
    model: str,
    stop: Event,
    *,
    level: str = "",
    prior: ModelCalibration | None = None,
) -> ModelCalibration:
    """Run the search of one model to its end (batch after batch), unless `stop` is set.

    `level` names the folder of a coarse search's evaluations (none for the search
    whose values the cases use); `prior`, a calibration to start from (its calibrated
    values and Jacobian).
    """
    section = campaign.file.calibration
    targets = tuple(t for t in section.targets if t in section.models[model])
    target_values = tuple(section.targets[t] for t in targets)
    adjustments = tuple(section.models[model][t] for t in targets)
    config = campaign.config(section.case, model)
    start = jacobian = None
    if prior is not None:
        # the values reached, as factors of this campaign's base values
        start = tuple(
            math.log(prior.updates[a.key] / _base_value(config, a.key)) for a in adjustments
        )
        jacobian = prior.jacobian
    search = SecantSearch(
        target_values,
        section.tolerance,
        campaign.calibration_steps,
        start=start,
        jacobian=jacobian,
    )
    evaluations = []
    while points := search.ask():
        if stop.is_set():
            raise _Stopped
        batch = [
            (point, updates, _realizations_at(campaign, out, model, point, updates, level))
            for point in points
            for updates in [_updates(config, adjustments, point.factors)]
        ]
        numbers = f"{points[0].evaluation}-{points[-1].evaluation}" if len(points) > 1 else ""
        outcomes = executor.run(
            [r for *_, runs in batch for r in runs],
            description=f"calibration {model} {level + ' ' if level else ''}"
            f"{numbers or points[0].evaluation}",
        )
        by_name = {o.realization.name: o for o in outcomes}
        means = []
        for point, updates, runs in batch:
            mean = _mean_targets([by_name[r.name] for r in runs], targets, model, point)
            evaluations.append(CalibrationEvaluation(point, updates, mean))
            means.append(mean)
        try:
            search.tell(means)
        except ValueError as error:
            raise ComputationError(f"calibration of model {model!r}: {error}") from None
    return ModelCalibration(
        model=model,
        targets=targets,
        target_values=target_values,
        adjustments=adjustments,
        evaluations=tuple(evaluations),
        best=search.best.evaluation,
        converged=search.converged,
        tolerance=section.tolerance,
        jacobian=search.current_jacobian,
        coarse=prior,
    )


def calibrate(
    campaign: Campaign,
    out: Path,
    executor: RealizationExecutor,
    *,
    on_calibrated: Callable[[ModelCalibration], None] | None = None,
) -> tuple[ModelCalibration, ...]:
    """Calibrate the models of ``[calibration]`` and return their calibrations.

    The models' searches run side by side (one thread each submits its batches), each
    deterministic on its own. `on_calibrated` is called in a model's thread as soon as
    its search has ended (its cases can run while the other models still calibrate),
    unless another model's search failed. Raises
    :class:`~beamparticle.errors.ComputationError` if a realization fails or a mean
    target is not positive.
    """
    section = campaign.file.calibration
    if section is None:
        return ()
    models, stop = list(campaign.calibrated_models), Event()
    if not models:
        return ()

    def search(model: str) -> ModelCalibration:
        prior = None
        if campaign.coarse is not None:
            prior = _calibrate_model(
                campaign.coarse, out, executor, model, stop, level=QUICK_LEVEL
            )
        calibration = _calibrate_model(campaign, out, executor, model, stop, prior=prior)
        if on_calibrated is not None and not stop.is_set():
            on_calibrated(calibration)
        return calibration

    with ThreadPoolExecutor(max_workers=len(models)) as pool:
        futures = [pool.submit(search, m) for m in models]
        with cancelled_on_error(executor):  # a signal: the searches' batches end at once
            for future in as_completed(futures):
                if future.exception() is not None:
                    stop.set()  # the other searches end after their running batch
        errors = [f.exception() for f in futures if f.exception() is not None]
        failures = [e for e in errors if not isinstance(e, _Stopped)]
        if failures:
            raise failures[0]
        return tuple(future.result() for future in futures)


def write_calibration(path: Path, calibrations: tuple[ModelCalibration, ...]) -> Path:
    """Write ``calibration.csv``: one row per model, level, evaluation and target.

    The level is ``quick`` for the evaluations of a coarse start, ``full`` for those of
    the search whose best values the cases run with (``best`` and ``converged`` are
    per level).
    """
    rows: dict[str, list] = {
        name: []
        for name in (
            "model",
            "level",
            "evaluation",
            "kind",
            "target",
            "key",
            "value",
            "target_value",
            "mean",
            "relative_error",
            "best",
            "converged",
        )
    }
    levels = [
        (level, calibration)
        for final in calibrations
        for level, calibration in ((QUICK_LEVEL, final.coarse), ("full", final))
        if calibration is not None
    ]
    for level, calibration in levels:
        for evaluation in calibration.evaluations:
            errors = calibration.relative_errors(evaluation)
            for k, target in enumerate(calibration.targets):
                key = calibration.adjustments[k].key
                is_best = evaluation.point.evaluation == calibration.best
                rows["model"].append(calibration.model)
                rows["level"].append(level)
                rows["evaluation"].append(evaluation.point.evaluation)
                rows["kind"].append(evaluation.point.kind)
                rows["target"].append(target)
                rows["key"].append(key)
                rows["value"].append(evaluation.updates[key])
                rows["target_value"].append(calibration.target_values[k])
                rows["mean"].append(evaluation.means[k])
                rows["relative_error"].append(errors[k])
                rows["best"].append(int(is_best))
                rows["converged"].append(int(is_best and calibration.converged))
    return write_csv(
        path, {name: np.asarray(values, dtype=object) for name, values in rows.items()}
    )
