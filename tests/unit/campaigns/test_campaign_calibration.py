"""Calibration recovers known parameters; failed realizations are reported, not fatal."""

import threading
from types import SimpleNamespace

import numpy as np
import pytest

from beamparticle.campaigns import calibration as module
from beamparticle.campaigns.resolve import load_campaign
from beamparticle.campaigns.runner import run_campaign
from beamparticle.campaigns.secant import SecantSearch
from beamparticle.errors import ComputationError
from beamparticle.io.tables import read_csv
from tests.campaign_helpers import TWO_CASES_TABLES, lattice_campaign, write_campaign

TRUE_STRAIN, TRUE_MODULUS = 1.5e-4, 30e9
TRUTH = (
    lattice_campaign(2, "")
    + f"""\
[cases.truth.failure]
critical_strain = {TRUE_STRAIN}
critical_rotation = {TRUE_STRAIN * 2e-3 / 1.2e-4}
[cases.truth.material]
young_modulus = {TRUE_MODULUS}
"""
)
CALIBRATION = """\
[calibration]
case = "{case}"
tolerance = 0.002
[calibration.targets]
peak_force = {peak_force!r}
displacement_at_peak = {displacement_at_peak!r}
[calibration.models.lattice]
peak_force = {{ key = "failure.critical_strain", scaled_with = ["failure.critical_rotation"] }}
displacement_at_peak = {{ key = "material.young_modulus" }}
"""
CALIBRATED = lattice_campaign(2, TWO_CASES_TABLES) + CALIBRATION


def truth_means(tmp_path, client, text=TRUTH) -> dict[str, float]:
    """The mean peak force and displacement at the peak of the campaign `text`'s case
    ``truth`` (the targets a calibration must find its parameters back from)."""
    row = run_campaign(
        load_campaign(write_campaign(tmp_path / "truth", text)), tmp_path / "t", client=client
    ).statistics.get("truth", "lattice")
    return {
        "peak_force": row.estimate("peak_force").mean,
        "displacement_at_peak": row.estimate("displacement_at_peak").mean,
    }


def test_search_of_a_linear_law_in_one_secant_step():
    search = SecantSearch((4100.0, 1.6e-4), 0.001, 5)
    while points := search.ask():
        # peak force ~ strain x modulus, displacement ~ strain: linear in the logarithms
        search.tell([(3400.0 * a * b, 1.34e-4 * a) for a, b in (p.factors for p in points)])
    assert search.converged
    assert [p.kind for p, _ in search.evaluated] == ["start", "difference", "difference", "secant"]
    a, b = search.best.factors
    assert a == pytest.approx(1.6 / 1.34) and a * b == pytest.approx(4100 / 3400)


def test_search_from_an_earlier_jacobian_skips_the_differences():
    """Started near the answer with a known Jacobian: the start, then secant steps only."""

    def law(points):
        return [(3400.0 * a * b, 1.34e-4 * a) for a, b in (p.factors for p in points)]

    jacobian = np.array([[1.0, 1.0], [1.0, 0.0]])  # d log(mean) / d log(factor), exact
    search = SecantSearch((4100.0, 1.6e-4), 0.001, 5, start=(0.1, 0.05), jacobian=jacobian)
    while points := search.ask():
        search.tell(law(points))
    assert [p.kind for p, _ in search.evaluated] == ["start", "secant"]
    assert search.evaluated[0][0].log_factors == (0.1, 0.05)
    assert search.converged
    # started at the answer: one evaluation
    answer = search.best.log_factors
    again = SecantSearch((4100.0, 1.6e-4), 0.001, 5, start=answer, jacobian=jacobian)
    while points := again.ask():
        again.tell(law(points))
    assert [p.kind for p, _ in again.evaluated] == ["start"] and again.converged


def test_calibration_recovers_the_strain_and_modulus_of_its_target(tmp_path, thread_client):
    targets = truth_means(tmp_path, thread_client)
    path = write_campaign(tmp_path / "calibrated", CALIBRATED.format(case="plain", **targets))
    outcome = run_campaign(load_campaign(path), tmp_path / "c", client=thread_client)
    (calibration,) = outcome.calibrations
    assert calibration.converged
    values = calibration.updates
    assert values["failure.critical_strain"] == pytest.approx(TRUE_STRAIN, rel=0.01)
    assert values["material.young_modulus"] == pytest.approx(TRUE_MODULUS, rel=0.01)
    # the ratio of the thresholds is kept
    ratio = values["failure.critical_rotation"] / values["failure.critical_strain"]
    assert ratio == pytest.approx(2e-3 / 1.2e-4, rel=1e-12)
    # every evaluation is in calibration.csv, one row per target; the same seeds each time
    table = read_csv(tmp_path / "c" / "calibration.csv")
    assert len(table["evaluation"]) == 2 * len(calibration.evaluations)
    assert table["best"].sum() == 2
    for evaluation in calibration.evaluations:
        folder = tmp_path / "c" / "calibration" / "lattice" / f"eval-{evaluation.point.evaluation}"
        assert sorted(p.name for p in folder.iterdir()) == ["seed-1", "seed-2"]
    # the other case ran with the calibrated values and nothing else changed
    notched = outcome.statistics.get("notched", "lattice")
    assert notched.n == 2
    summary = tmp_path / "c" / "cases" / "notched" / "lattice" / "seed-1" / "summary.json"
    text = summary.read_text()
    assert repr(values["failure.critical_strain"]) in text
    # the calibration case's runs are those of the best evaluation
    best = tmp_path / "c" / "calibration" / "lattice" / f"eval-{calibration.best}" / "seed-1"
    plain = tmp_path / "c" / "cases" / "plain" / "lattice" / "seed-1"
    assert (best / "force_displacement.csv").read_bytes() == (
        plain / "force_displacement.csv"
    ).read_bytes()
    assert outcome.statistics.get("plain", "lattice").estimate("peak_force").mean == pytest.approx(
        targets["peak_force"], rel=0.002
    )


def test_a_calibration_started_on_the_quick_version_meets_the_full_targets(
    tmp_path, thread_client
):
    """``start = "quick"``: the coarse search first (6 mm cells, one mesh), then the full
    one from its values and Jacobian, without finite differences; the values the cases
    use are the full search's."""
    targets = truth_means(tmp_path, thread_client)
    text = CALIBRATED.format(case="plain", **targets).replace(
        "tolerance = 0.002\n", 'tolerance = 0.002\nstart = "quick"\n'
    )
    text += "[quick]\nrealizations = 1\nstudy_quick = false\n"
    text += "[quick.overrides.lattice]\ncell_size = 0.006\n"
    path = write_campaign(tmp_path / "calibrated", text)
    campaign = load_campaign(path)
    assert campaign.coarse is not None and campaign.coarse.quick
    outcome = run_campaign(campaign, tmp_path / "c", client=thread_client)
    (calibration,) = outcome.calibrations
    coarse = calibration.coarse
    assert coarse is not None and coarse.converged
    assert calibration.converged
    assert "difference" not in [e.point.kind for e in calibration.evaluations]
    assert len(calibration.evaluations) < len(coarse.evaluations)
    # the full search started where the coarse one ended, and met the full targets
    first = calibration.evaluations[0].updates
    assert first["failure.critical_strain"] == pytest.approx(
        coarse.updates["failure.critical_strain"], rel=1e-12
    )
    values = calibration.updates
    assert values["failure.critical_strain"] == pytest.approx(TRUE_STRAIN, rel=0.01)
    assert values["material.young_modulus"] == pytest.approx(TRUE_MODULUS, rel=0.01)
    root = tmp_path / "c" / "calibration" / "lattice"
    assert sorted(p.name for p in (root / "quick" / "eval-0").iterdir()) == ["seed-1"]
    assert sorted(p.name for p in (root / "eval-0").iterdir()) == ["seed-1", "seed-2"]
    table = read_csv(tmp_path / "c" / "calibration.csv")
    levels = list(table["level"])
    assert levels.count("quick") == 2 * len(coarse.evaluations)
    assert levels.count("full") == 2 * len(calibration.evaluations)
    assert table["best"].sum() == 4  # one best evaluation per level, two targets
    # the case runs with the full search's values
    summary = tmp_path / "c" / "cases" / "notched" / "lattice" / "seed-1" / "summary.json"
    assert repr(values["failure.critical_strain"]) in summary.read_text()


def test_a_model_calibrated_on_some_targets_meets_them_and_reports_the_rest(
    tmp_path, thread_client
):
    """The Mazars model's way: the threshold for the peak force, the displacement a result."""
    truth = lattice_campaign(2, f"[cases.truth.failure]\ncritical_strain = {TRUE_STRAIN}\n")
    truth += f"critical_rotation = {TRUE_STRAIN * 2e-3 / 1.2e-4}\n"
    targets = truth_means(tmp_path, thread_client, truth)
    targets["displacement_at_peak"] *= 2.0
    text = CALIBRATED.format(case="plain", **targets).replace(
        'displacement_at_peak = { key = "material.young_modulus" }\n', ""
    )
    path = write_campaign(tmp_path / "calibrated", text)
    outcome = run_campaign(load_campaign(path), tmp_path / "c", client=thread_client)
    (calibration,) = outcome.calibrations
    assert calibration.targets == ("peak_force",)
    assert calibration.converged  # the unreachable displacement is not its target
    assert calibration.updates["failure.critical_strain"] == pytest.approx(TRUE_STRAIN, rel=0.01)
    assert "material.young_modulus" not in calibration.updates
    table = read_csv(tmp_path / "c" / "calibration.csv")
    assert set(table["target"]) == {"peak_force"}
    assert len(table["evaluation"]) == len(calibration.evaluations)


def test_failed_realizations_are_reported_and_the_rest_aggregated(tmp_path, thread_client):
    # 1 cm plates on 5 mm cells: some meshes leave a plate on fewer than two cells
    text = lattice_campaign(4, "[cases.narrow.bending]\nplate_width = 0.01\n[cases.wide]\n")
    outcome = run_campaign(
        load_campaign(write_campaign(tmp_path, text)), tmp_path / "out", client=thread_client
    )
    failed = {(f.realization.case, f.realization.seed) for f in outcome.failures}
    assert failed == {("narrow", 1), ("narrow", 2)}
    table = read_csv(tmp_path / "out" / "failures.csv")
    assert list(table["seed"]) == [1.0, 2.0]
    assert all("plate_width" in error for error in table["error"])
    cases = read_csv(tmp_path / "out" / "cases.csv")
    assert list(cases["n"]) == [2.0, 4.0] and list(cases["n_failed"]) == [2.0, 0.0]
    assert not (tmp_path / "out" / "cases" / "narrow" / "lattice" / "seed-1").exists()


def test_a_failed_realization_stops_the_calibration(tmp_path, thread_client):
    text = lattice_campaign(2, "[cases.narrow.bending]\nplate_width = 0.01\n")
    text += CALIBRATION.format(case="narrow", peak_force=4000.0, displacement_at_peak=2e-5)
    campaign = load_campaign(write_campaign(tmp_path, text))
    with pytest.raises(ComputationError, match="evaluation 0: seed 1 failed .*plate_width"):
        run_campaign(campaign, tmp_path / "out", client=thread_client)


def test_a_model_calibrated_first_runs_its_cases_while_the_others_calibrate(monkeypatch):
    """The slow model's search only ends once the fast model's cases have started."""
    fast_cases_started = threading.Event()

    def search(campaign, out, executor, model, stop, **_):
        if model == "slow":
            assert fast_cases_started.wait(timeout=10), "the fast model's cases waited"
        return SimpleNamespace(model=model)

    monkeypatch.setattr(module, "_calibrate_model", search)
    campaign = SimpleNamespace(
        file=SimpleNamespace(calibration=object()),
        calibrated_models=("slow", "fast"),
        coarse=None,
    )
    started = []

    def on_calibrated(calibration):
        started.append(calibration.model)
        if calibration.model == "fast":
            fast_cases_started.set()

    calibrations = module.calibrate(campaign, None, None, on_calibrated=on_calibrated)
    assert [c.model for c in calibrations] == ["slow", "fast"]
    assert started == ["fast", "slow"]
