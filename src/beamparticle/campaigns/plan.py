"""The realizations of a campaign and where they go in its output directory.

Layout of ``OUT/``::

    campaign.json                           the resolved campaign (checked on resume)
    shared/drying-<hash>.npz                the FE dryings, one per specimen and [drying]
    shared/stage-<fingerprint>.pkl          the lattice shrinkage stages, one per seed and
                                            drying (the notch is cut after it)
    calibration/<model>/eval-<k>/seed-<n>/  the runs of each calibration evaluation
    cases/<case>/<model>/seed-<n>/          the runs of the cases

Each ``seed-<n>`` directory is an ordinary run directory
(:func:`beamparticle.study.run_study`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from beamparticle.campaigns.drying_cache import drying_input_of
from beamparticle.campaigns.realization import Realization, config_as_run
from beamparticle.campaigns.resolve import Campaign
from beamparticle.sections import with_updates
from beamparticle.study import get_study

__all__ = ["realizations_of", "case_group", "SHARED", "CASES", "CALIBRATION"]

SHARED = "shared"
CASES = "cases"
CALIBRATION = "calibration"


def case_group(case: str, model: str) -> str:
    """The group (and relative directory) of the realizations of `case` and `model`."""
    return f"{CASES}/{case}/{model}"


def realizations_of(
    campaign: Campaign,
    out: Path,
    case: str,
    model: str,
    *,
    group: str,
    updates: dict[str, Any] | None = None,
) -> list[Realization]:
    """Return the realizations of `case` and `model`, one per seed, in `out`/`group`.

    `updates` (dotted study keys, the calibrated values) change the case's config.
    """
    base = campaign.config(case, model)
    if updates:
        base = with_updates(base, updates)
    quick = campaign.study_quick
    drying = drying_input_of(config_as_run(base, quick))
    shares_stages = drying is not None and get_study(base.study).shares_stages
    setup = campaign.model(model)
    realizations = []
    for k, seed in enumerate(setup.seeds):
        files = {"output.files": "tables"} if k and setup.realization_files == "first" else {}
        realizations.append(
            Realization(
                group=group,
                case=case,
                model=model,
                seed=seed,
                config=with_updates(base, {"seed": seed, **files}),
                quick=quick,
                directory=out / group / f"seed-{seed}",
                drying=drying,
                shares_stages=shares_stages,
            )
        )
    return realizations
