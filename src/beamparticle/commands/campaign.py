"""The ``beamparticle campaign`` command: Monte Carlo campaigns on dask.distributed."""

from __future__ import annotations

import logging
import signal
import time
from pathlib import Path
from typing import Annotated

import typer

from beamparticle.errors import ComputationError, InputError
from beamparticle.terminal import (
    EXIT_COMPUTATION_ERROR,
    Interrupted,
    configure_logging,
    fail,
)

__all__ = ["campaign"]


def _default_out(source: Path) -> Path:
    return Path("runs") / f"{source.stem}-{time.strftime('%Y%m%d-%H%M%S')}"


def _group_line(group) -> str:
    """One line for a finished case of a model (or calibration evaluation)."""
    import math

    from beamparticle.campaigns.quantities import read_realization
    from beamparticle.campaigns.statistics import estimate
    from beamparticle.campaigns.verdicts import format_estimate

    finished = [o for o in group.outcomes if o.status != "failed"]
    peaks = [
        read_realization(o.realization.directory, o.realization.seed).peak_force for o in finished
    ]
    parts = [f"{group.count('computed')} computed"]
    if group.count("skipped"):
        parts.append(f"{group.count('skipped')} complete already")
    if group.count("failed"):
        parts.append(f"{group.count('failed')} failed (failures.csv)")
    line = f"{group.group}: {', '.join(parts)}"
    if not any(math.isfinite(peak) for peak in peaks):  # a test without a force (surface)
        return line
    return f"{line}; peak {format_estimate('peak_force', estimate(peaks))}"


def campaign(
    campaign_file: Annotated[Path, typer.Argument(help="campaign file (TOML)")],
    out: Annotated[Path | None, typer.Option("--out", help="output directory")] = None,
    resume: Annotated[
        bool, typer.Option("--resume", help="continue the campaign already in --out")
    ] = False,
    workers: Annotated[
        int | None,
        typer.Option(
            "--workers", help="local worker processes, at most the cores (default: cores)"
        ),
    ] = None,
    scheduler: Annotated[
        str | None,
        typer.Option(
            "--scheduler",
            help="existing dask scheduler, tcp://HOST:PORT (tls:// with dask's TLS config)",
        ),
    ] = None,
    quick: Annotated[bool, typer.Option("--quick", help="small, fast version")] = False,
    verbose: Annotated[bool, typer.Option("--verbose", "-v", help="log progress")] = False,
) -> None:
    """Run the Monte Carlo campaign of CAMPAIGN_FILE: cases x realizations, calibration."""
    import distributed  # noqa: F401  (configures its loggers on import: quieten them after)

    from beamparticle import api
    from beamparticle.campaigns.resume import CAMPAIGN_FILE

    configure_logging(verbose)
    # dask logs every worker start and stop at INFO, and its errors with tracebacks (a
    # lost scheduler): the campaign reports what failed itself, in one line and in
    # failures.csv; --verbose shows dask's own account
    logging.getLogger("distributed").setLevel(logging.INFO if verbose else logging.CRITICAL)
    if not verbose:  # dask's configuration sets some of its loggers' levels apart
        for name in list(logging.root.manager.loggerDict):
            if name.startswith("distributed."):
                logging.getLogger(name).setLevel(logging.CRITICAL)
    if workers is not None and scheduler is not None:
        fail("--workers: not with --scheduler (the scheduler's workers run the campaign)")
    target = out or _default_out(campaign_file)
    try:
        run = api.campaign(
            campaign_file,
            target,
            resume=resume,
            workers=workers,
            scheduler=scheduler,
            quick=quick,
            on_group=lambda group: typer.echo(_group_line(group)),
        )
        outcome = run.outcome
    except InputError as error:
        fail(str(error))
    except ComputationError as error:
        typer.echo(f"error: {error}", err=True)
        raise typer.Exit(EXIT_COMPUTATION_ERROR) from None
    except (Interrupted, KeyboardInterrupt) as interrupted:
        # the realizations complete are kept (each run directory is whole or absent)
        signum = getattr(interrupted, "signum", signal.SIGINT)
        if (target / CAMPAIGN_FILE).is_file():
            typer.echo(
                f"interrupted: the realizations complete are kept in {target}; "
                "run the same command with --resume to go on",
                err=True,
            )
        else:  # stopped before the campaign started (connecting, starting workers)
            typer.echo("interrupted: nothing written", err=True)
        raise typer.Exit(128 + signum) from None
    typer.echo(
        f"campaign: results in {outcome.directory} ({outcome.computed} realizations computed, "
        f"{outcome.skipped} complete already, {len(outcome.failures)} failed, "
        f"{outcome.wall_time:.1f} s)"
    )
    for calibration in outcome.calibrations:
        values = ", ".join(f"{k} = {v:.6g}" for k, v in calibration.updates.items())
        state = "converged" if calibration.converged else "NOT converged"
        typer.echo(f"  calibration of {calibration.model}: {values} ({state})")
    report = run.summary.get("settings", {}).get("report")
    if isinstance(report, dict) and report.get("file"):
        typer.echo(f"  report: {outcome.directory / report['file']}")
