"""A realization whose run stopped before its end because its solver found no next state
(``no_convergence``) is a failed realization: in ``failures.csv``, out of the means, and
failed again (not run again) on a resume."""

import json
import math

import pytest

from beamparticle.campaigns import realization as realization_module
from beamparticle.campaigns.resolve import load_campaign
from beamparticle.campaigns.runner import run_campaign
from beamparticle.io.tables import read_csv
from beamparticle.study import RunOutcome
from tests.campaign_helpers import lattice_campaign, write_campaign

CYCLE = "the contact states found no consistent set at load 0.0001 (a cycle)"


@pytest.fixture
def seed_2_unconverged(monkeypatch):
    """The runs of seed 2 stop on no_convergence (as their solver would, found in no
    small case: the reference study met one in 70 runs, now over as no_load_path)."""
    real = realization_module.run_study

    def run_study(config, out, **options):
        outcome = real(config, out, **options)
        if config.seed != 2:
            return outcome
        path = outcome.directory / "summary.json"
        summary = json.loads(path.read_text())
        summary["results"].update(stop_reason="no_convergence", stop_detail=CYCLE)
        path.write_text(json.dumps(summary))
        return RunOutcome(outcome.directory, summary)

    monkeypatch.setattr(realization_module, "run_study", run_study)


def test_a_run_stopped_on_no_convergence_is_a_failed_realization(
    tmp_path, thread_client, seed_2_unconverged
):
    path = write_campaign(tmp_path, lattice_campaign(3, "[cases.plain]\n"))
    out = tmp_path / "out"
    outcome = run_campaign(load_campaign(path), out, client=thread_client)
    assert [f.realization.seed for f in outcome.failures] == [2]
    assert outcome.failures[0].error == f"stopped on no_convergence: {CYCLE}"
    failures = read_csv(out / "failures.csv")
    assert list(failures["seed"]) == [2]
    assert str(failures["error"][0]).startswith("stopped on no_convergence: the contact")
    # out of the means: the mean is that of seeds 1 and 3, and the case says one failed
    row = outcome.statistics.get("plain", "lattice")
    assert row.n == 2 and row.failed_seeds == (2,)
    peaks = [
        json.loads((out / f"cases/plain/lattice/seed-{s}/summary.json").read_text())["results"][
            "peak_force_N"
        ]
        for s in (1, 3)
    ]
    assert row.estimate("peak_force").mean == pytest.approx(math.fsum(peaks) / 2, rel=1e-15)
    cases = read_csv(out / "cases.csv")
    assert list(cases["n"]) == [2] and list(cases["n_failed"]) == [1]
    assert "no_convergence" not in str(cases["stop_reasons"][0])
    # its directory stays; a resume reads it again as failed and runs nothing
    again = run_campaign(load_campaign(path), out, resume=True, client=thread_client)
    assert again.computed == 0
    assert [f.realization.seed for f in again.failures] == [2]
