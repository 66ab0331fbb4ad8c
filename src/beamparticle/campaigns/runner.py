"""A whole campaign: calibration, the cases, the aggregated outputs and the report.

:func:`run_campaign` prepares ``OUT`` (:mod:`~beamparticle.campaigns.resume`), runs
the calibration if any (:mod:`~beamparticle.campaigns.calibration`), then every case of
every model with the calibrated values (the calibration case reuses the runs of the
best evaluation: they are the same runs), and writes the tables, figures, crack
patterns, ``summary.json`` and the report. Realizations run on a dask client
(:mod:`~beamparticle.campaigns.cluster`); :func:`run_campaign` takes the client, so the
same campaign runs on a local cluster, a remote one or in threads.
"""

from __future__ import annotations

import logging
import shutil
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from beamparticle.campaigns.aggregate import CampaignStatistics, aggregate
from beamparticle.campaigns.calibration import ModelCalibration, calibrate, write_calibration
from beamparticle.campaigns.cluster import campaign_client
from beamparticle.campaigns.executor import GroupOutcome, RealizationExecutor, cancelled_on_error
from beamparticle.campaigns.figures import plot_mean_curves, plot_peaks, plot_time_statistics
from beamparticle.campaigns.outputs import (
    summary_data,
    write_patterns,
    write_summary,
    write_tables,
)
from beamparticle.campaigns.plan import SHARED, case_group, realizations_of
from beamparticle.campaigns.realization import Realization, RealizationOutcome, is_complete
from beamparticle.campaigns.report import report_text
from beamparticle.campaigns.resolve import Campaign
from beamparticle.campaigns.resume import check_output, start_output
from beamparticle.campaigns.stage_cache import SharedStages
from beamparticle.errors import ComputationError, InputError
from beamparticle.io.rundir import remove_run, write_atomically
from beamparticle.io.summary import write_json
from beamparticle.progress import NullProgress, Progress

__all__ = ["CampaignOutcome", "ClusterOptions", "run_campaign"]

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class CampaignOutcome:
    """What a campaign did and produced.

    Attributes
    ----------
    directory : Path
        The output directory.
    statistics : CampaignStatistics
        The statistics of every case x model.
    calibrations : tuple of ModelCalibration
        The calibration of each calibrated model.
    failures : tuple of RealizationOutcome
        The failed realizations of the cases.
    computed, skipped : int
        Realizations computed by this run, and found complete (resume).
    resumed : bool
        Whether an earlier run was resumed.
    wall_time : float
        Wall time of the campaign (s).
    """

    directory: Path
    statistics: CampaignStatistics
    calibrations: tuple[ModelCalibration, ...]
    failures: tuple[RealizationOutcome, ...]
    computed: int
    skipped: int
    resumed: bool
    wall_time: float


def _reuse_calibration_runs(
    campaign: Campaign, out: Path, calibrations, runs: list[Realization]
) -> None:
    """Copy the best evaluation's runs of the calibration case into the case's place."""
    best = {c.model: c.best for c in calibrations}
    for realization in runs:
        if realization.model not in best or is_complete(realization):
            continue
        source = (
            out
            / "calibration"
            / realization.model
            / f"eval-{best[realization.model]}"
            / f"seed-{realization.seed}"
        )
        if not (source / "summary.json").exists():
            continue
        staging = realization.directory.with_name(f".seed-{realization.seed}.copy.partial")
        shutil.rmtree(staging, ignore_errors=True)
        shutil.copytree(source, staging)
        if realization.directory.exists():
            try:  # an earlier run's files only: the realization's own run names the others
                remove_run(realization.directory)
            except InputError:
                shutil.rmtree(staging)
                continue
        staging.rename(realization.directory)


def _case_runs(campaign: Campaign, out: Path, models, calibrations) -> list[Realization]:
    """The realizations of every case of `models` (names), with the calibrated values."""
    updates = {c.model: c.updates for c in calibrations}
    runs = []
    for case in campaign.cases:
        for model in (m for m in campaign.models if m.name in models):
            group_runs = realizations_of(
                campaign,
                out,
                case,
                model.name,
                group=case_group(case, model.name),
                updates=updates.get(model.name),
            )
            if calibrations and case == campaign.file.calibration.case:
                _reuse_calibration_runs(campaign, out, calibrations, group_runs)
            runs += group_runs
    return runs


def _write_outputs(campaign: Campaign, out: Path, statistics, calibrations, failures) -> None:
    seeds = {m.name: list(m.seeds) for m in campaign.models}
    source = campaign.source.name
    write_tables(out, statistics, failures)
    write_atomically(out / "mean_curves.png", lambda path: plot_mean_curves(statistics, path))
    write_atomically(out / "peaks.png", lambda path: plot_peaks(statistics, path))
    if any(row.time_statistics is not None for row in statistics.rows):
        write_atomically(
            out / "statistics_vs_time.png", lambda path: plot_time_statistics(statistics, path)
        )
    patterns = write_patterns(out, statistics)
    data = summary_data(statistics, calibrations, source=source, quick=campaign.quick, seeds=seeds)
    write_summary(out, data)
    report = campaign.file.report
    if report is not None:
        text = report_text(
            report,
            statistics,
            calibrations,
            source=source,
            quick=campaign.quick,
            seeds=seeds,
            calibration_case=campaign.file.calibration.case if campaign.file.calibration else None,
            uncalibrated=tuple(
                m
                for m in (campaign.file.calibration.models if campaign.file.calibration else ())
                if m not in campaign.calibrated_models
            ),
            patterns=patterns,
            failures=failures,
        )
        write_atomically(out / report.file, lambda path: path.write_text(text, encoding="utf-8"))


@dataclass(frozen=True)
class ClusterOptions:
    """Where the realizations run when no client is given (:func:`campaign_client`).

    Attributes
    ----------
    workers : int or None
        Workers of the local cluster (default: one per core).
    scheduler : str or None
        Address of an existing scheduler (``tcp://host:port``) instead.
    processes : bool
        Worker processes (true) or threads of this process.
    """

    workers: int | None = None
    scheduler: str | None = None
    processes: bool = True


def run_campaign(
    campaign: Campaign,
    out: str | Path,
    *,
    resume: bool = False,
    client=None,
    cluster: ClusterOptions | None = None,
    progress: Progress | None = None,
    on_group: Callable[[GroupOutcome], None] | None = None,
) -> CampaignOutcome:
    """Run `campaign` into the directory `out` and return what it did.

    The realizations run on the dask `client`, or else on the cluster of `cluster`
    (default: a local cluster, one worker per core), started once `out` is ready.
    With `resume` an earlier run of the same campaign in `out` is continued: complete
    realizations are skipped. Raises :class:`~beamparticle.errors.InputError` for an
    `out` that holds something else (nothing written), and
    :class:`~beamparticle.errors.ComputationError` if the calibration cannot go on or
    the connection to the scheduler of `cluster` is lost.
    `on_group` is called when the realizations of a case of a model are all over.
    """
    started = time.perf_counter()
    out = Path(out).absolute()
    resumed = check_output(campaign, out, resume=resume)
    if client is None:
        options = cluster or ClusterOptions()
        with campaign_client(
            workers=options.workers, scheduler=options.scheduler, processes=options.processes
        ) as own_client:
            try:
                return _run(campaign, out, own_client, resumed, started, progress, on_group)
            except Exception as error:
                if own_client.status == "running":
                    raise
                raise ComputationError(
                    f"lost the connection to the dask scheduler "
                    f"{options.scheduler or 'of the local cluster'} ({type(error).__name__}); "
                    f"the realizations complete are kept in {out}: run the same command "
                    "with --resume to go on"
                ) from None
    return _run(campaign, out, client, resumed, started, progress, on_group)


def _run(campaign, out, client, resumed, started, progress, on_group) -> CampaignOutcome:
    start_output(campaign, out, resumed=resumed)
    executor = RealizationExecutor(
        client, out / SHARED, progress=progress or NullProgress(), on_group=on_group
    )
    (out / SHARED).mkdir(exist_ok=True)
    calibrated = campaign.calibrated_models
    free = [m.name for m in campaign.models if m.name not in calibrated]
    # the models that are not calibrated run their cases during the calibration
    with ThreadPoolExecutor(max_workers=1) as pool, cancelled_on_error(executor):
        free_outcomes = pool.submit(
            executor.run, _case_runs(campaign, out, free, ()), description="realizations"
        )
        # a calibrated model's cases start as soon as its own search has ended
        done: dict[str, list] = {}

        def run_cases(calibration) -> None:
            runs = _case_runs(campaign, out, [calibration.model], (calibration,))
            done[calibration.model] = executor.run(
                runs, description=f"realizations, {calibration.model} calibrated"
            )

        calibrations = calibrate(campaign, out, executor, on_calibrated=run_cases)
        if calibrations:
            write_atomically(
                out / "calibration.csv", lambda path: write_calibration(path, calibrations)
            )
        outcomes = [o for c in calibrations for o in done[c.model]]
        outcomes += free_outcomes.result()
    groups = []
    for case in campaign.cases:
        for model in campaign.models:
            group = case_group(case, model.name)
            groups.append(
                (case, model.name, [o for o in outcomes if o.realization.group == group])
            )
    statistics = aggregate(groups, campaign.file.reference)
    failures = [o for o in outcomes if o.status == "failed"]
    if not failures:  # the shrinkage stages kept for the runs that share them are done
        SharedStages(out / SHARED).clear()
    _write_outputs(campaign, out, statistics, calibrations, failures)
    wall_time = time.perf_counter() - started
    write_json(
        out / "timing.json",
        {
            "wall_time_s": wall_time,
            "computed": executor.computed,
            "skipped": executor.skipped,
            "workers": len(client.nthreads()),
            "scheduler": client.scheduler.address if client.scheduler else None,
        },
    )
    return CampaignOutcome(
        directory=out,
        statistics=statistics,
        calibrations=calibrations,
        failures=tuple(failures),
        computed=executor.computed,
        skipped=executor.skipped,
        resumed=resumed,
        wall_time=wall_time,
    )
