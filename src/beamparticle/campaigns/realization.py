"""One realization of a campaign: one ordinary study run, and the task that runs it.

A :class:`Realization` is a case (or a calibration evaluation) of one model with one
seed, run by :func:`run_realization` (a dask task) with
:func:`beamparticle.study.run_study` into its own run directory, which appears whole or
not at all. A realization is complete when its directory holds a ``summary.json`` whose
config is the config it is planned with (:func:`is_complete`): that is how a resumed
campaign knows what to skip. A run that raised has failed; so has one that ran but
stopped before its end because its solver found no next state (a stop of
:data:`FAILED_STOPS`, ``no_convergence``): its directory stays, for a look, but its
figures are those of a truncated run, and it counts as failed (in ``failures.csv``, out
of the means and the calibration), computed or read again on a resume
(:func:`completed_outcome`).
"""

from __future__ import annotations

import json
import logging
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from pydantic import BaseModel

from beamparticle.campaigns.drying_cache import DryingInput, SharedDrying
from beamparticle.campaigns.stage_cache import SharedStages
from beamparticle.stopping import StopReason
from beamparticle.study import get_study, run_study

__all__ = [
    "Realization",
    "RealizationOutcome",
    "FAILED_STOPS",
    "config_as_run",
    "is_complete",
    "completed_outcome",
    "run_realization",
]

#: the stops of a run that make it a failed realization: its solver found no next state
#: before the run's end (a test whose specimen has broken through ends as
#: ``no_load_path`` instead, over)
FAILED_STOPS = (StopReason.NO_CONVERGENCE,)

logger = logging.getLogger(__name__)


def config_as_run(config: BaseModel, quick: bool) -> BaseModel:
    """Return `config` as :func:`~beamparticle.study.run_study` runs it with `quick`."""
    return get_study(config.study).quick_config(config) if quick else config


@dataclass(frozen=True)
class Realization:
    """A planned study run of a campaign.

    Attributes
    ----------
    group : str
        What it belongs to, as a path: ``cases/<case>/<model>`` or
        ``calibration/<model>/eval-<k>``.
    case : str
        The case it runs.
    model : str
        The model it runs.
    seed : int
        Its seed (the random mesh).
    config : BaseModel
        The study config given to run_study, its seed set.
    quick : bool
        Whether run_study applies the study's quick transform.
    directory : Path
        Its run directory (absolute).
    drying : DryingInput or None
        The shared FE drying it reads, if any.
    shares_stages : bool
        Whether its lattice shrinkage stage may be shared with the realizations of the
        same seed and drying (:mod:`~beamparticle.campaigns.stage_cache`).
    """

    group: str
    case: str
    model: str
    seed: int
    config: BaseModel
    quick: bool
    directory: Path
    drying: DryingInput | None = None
    shares_stages: bool = False

    @property
    def name(self) -> str:
        """A unique name: the group and the seed."""
        return f"{self.group}/seed-{self.seed}"


RealizationStatus = Literal["computed", "skipped", "failed"]


@dataclass(frozen=True)
class RealizationOutcome:
    """What became of a realization: computed, skipped (complete already) or failed.

    ``seconds`` is the wall time of its run (s; 0 if it did not run): it only orders
    later tasks (:class:`~beamparticle.campaigns.executor.RealizationExecutor`), never
    an output.
    """

    realization: Realization
    status: RealizationStatus
    error: str = ""
    seconds: float = 0.0


def _expected_config(realization: Realization) -> dict:
    data = config_as_run(realization.config, realization.quick).model_dump(mode="json")
    return json.loads(json.dumps(data))


def is_complete(realization: Realization) -> bool:
    """True if the realization's run directory holds its finished run.

    A directory with another config (an earlier campaign) does not count, and is
    replaced when the realization runs.
    """
    summary = realization.directory / "summary.json"
    if not summary.exists():
        return False
    try:
        stored = json.loads(summary.read_text(encoding="utf-8")).get("config")
    except (OSError, ValueError):
        return False
    if stored != _expected_config(realization):
        logger.warning("%s was run with another config: it runs again", realization.directory)
        return False
    return True


def _failed_stop(results: dict) -> str:
    """The error of a run whose `results` (its summary's) say it stopped on a failure
    (:data:`FAILED_STOPS`), else ``""``."""
    reason = results.get("stop_reason")
    if reason not in FAILED_STOPS:
        return ""
    return " ".join(f"stopped on {reason}: {results.get('stop_detail', '')}".split())


def completed_outcome(realization: Realization) -> RealizationOutcome:
    """The outcome of a complete realization (:func:`is_complete`): skipped, or failed if
    its run stopped on a failure (:data:`FAILED_STOPS`)."""
    summary = json.loads((realization.directory / "summary.json").read_text(encoding="utf-8"))
    error = _failed_stop(summary.get("results", {}))
    return RealizationOutcome(realization, "failed" if error else "skipped", error)


def run_realization(realization: Realization, shared: Path, *_after) -> RealizationOutcome:
    """Run `realization` (a dask task) and return its outcome; never raises.

    `shared` is the directory of the shared dryings and shrinkage stages
    (:class:`~beamparticle.campaigns.stage_cache.SharedStages`); the arguments `_after`
    (the dryings it reads, the realization that runs its shrinkage stage first) only
    order the task after theirs. The run uses one BLAS thread whatever the worker's
    environment.
    """
    from threadpoolctl import threadpool_limits

    started = time.perf_counter()
    # the case's [shrinkage] drying, computed first, or the dryings a study makes itself
    computed_first = realization.drying is not None
    solver = None
    if computed_first or get_study(realization.config.study).reads_dryings:
        solver = SharedDrying(Path(shared), computed_first=computed_first)
    stages = SharedStages(Path(shared)) if realization.shares_stages else None
    try:
        with threadpool_limits(limits=1):
            outcome = run_study(
                realization.config,
                realization.directory,
                quick=realization.quick,
                overwrite=True,
                drying_solver=solver,
                stage_checkpoints=stages,
            )
    except Exception as error:  # a failed realization is reported, the campaign goes on
        message = " ".join(f"{type(error).__name__}: {error}".split())
        return RealizationOutcome(
            realization, "failed", message, seconds=time.perf_counter() - started
        )
    seconds = time.perf_counter() - started
    error = _failed_stop(outcome.summary["results"])
    if error:  # it ran, but stopped before its end: a failed realization
        return RealizationOutcome(realization, "failed", error, seconds=seconds)
    return RealizationOutcome(realization, "computed", seconds=seconds)
