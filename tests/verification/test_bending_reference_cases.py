"""The reference beam (840 x 100 mm, 2 mm cells) on the seeds where the bending test after
drying went wrong: each case ran to a false stop before (a mechanism in the resting
stage, plates that pulled in an avalanche, an "ill-conditioned" stop, a test that could
not start). Slow (20-60 s each): run by hand with ``pytest -m slow``."""

from pathlib import Path

import numpy as np
import pytest

from beamparticle.stopping import StopReason
from beamparticle.study import load_study, parse_study, run_study

EXAMPLES = Path(__file__).parents[2] / "examples"
#: the lattice parameters calibrated on case 1 by the reference-study campaign
CALIBRATED = {
    "failure": {
        "critical_strain": 1.4949771811315903e-4,
        "critical_rotation": 0.0024916286352193173,
    },
    "material": {"young_modulus": 34647109192.01292},
}

pytestmark = pytest.mark.slow


def run(tmp_path, example, seed, **sections):
    data = load_study(EXAMPLES / example).model_dump()
    data["seed"] = seed
    for section, values in sections.items():
        data[section].update(values)
    config = parse_study({k: v for k, v in data.items() if v is not None}, source=example)
    outcome = run_study(config, tmp_path / "run")
    return outcome.summary["results"], np.genfromtxt(
        tmp_path / "run" / "events.csv", delimiter=",", names=True, dtype=None, encoding="utf-8"
    )


def test_the_dried_beam_rests_on_its_supports_and_is_tested(tmp_path):
    """Seed 10 at the calibrated values: every point of the left support slipped under
    the weight and the beam, held by friction only, stopped as a mechanism before its
    test. The pin holds it now."""
    results, events = run(tmp_path, "drying_bending_fe.toml", 10, **CALIBRATED)
    assert results["peak_force_N"] > 300.0
    assert results["stop_reason"] == StopReason.FORCE_FRACTION


def test_the_plates_never_pull_in_an_avalanche(tmp_path):
    """Half the shrinkage, seed 2: a long avalanche after the peak held plate points
    closed in tension (they had flipped too often at one load) and the force went to
    -430 N. Every recorded state now has the plates pushing, and the avalanche ends
    with no load path left (it stopped before with the beam still carrying 29 % of its
    peak: the supports had been opened before the loading plate that pulled)."""
    results, events = run(
        tmp_path, "drying_bending_fe.toml", 2, drying={"shrinkage_coefficient": 5e-4}
    )
    peak = results["peak_force_N"]
    bending = events[events["stage"] == "bending"]
    assert peak > 300.0
    assert bending["force_N"].min() > -1e-9 * peak
    assert bending["force_N"][-1] < 0.1 * peak
    assert "no load path is left" in results["stop_detail"]


def test_an_avalanche_runs_until_the_beam_breaks_through(tmp_path):
    """7 days of drying, seed 2: an avalanche at 0.28 mm opened every support point
    first and the run stopped, "no load path", with the beam carrying 64 % of its
    peak. The loading plate now lets go first, and the test goes on until the beam
    breaks through, carrying next to nothing."""
    drying = {"duration": 7 * 86400.0, "output_times": None}
    results, events = run(tmp_path, "drying_bending_fe.toml", 2, drying=drying)
    assert "the specimen broke through" in results["stop_detail"]
    bending = events[events["stage"] == "bending"]
    assert bending["force_N"][-1] < 0.1 * results["peak_force_N"]


@pytest.mark.parametrize("plates", ["hinged", "square"])
def test_a_beam_broken_through_is_diagnosed_not_called_ill_conditioned(tmp_path, plates):
    """Seed 6 of the reference beam: after its first avalanche two halves touch at a few
    points, a near-mechanism the exact rank test missed ("an ill-conditioned state").
    With square plates the halves are nearly free (held to 1e-5 of the stiffness); on
    hinged plates they are free, the broken beam turning with its plates."""
    results, _ = run(tmp_path, "three_point_bending.toml", 6, bending={"plates": plates})
    assert results["stop_reason"] == StopReason.NO_LOAD_PATH
    assert "the specimen broke through" in results["stop_detail"]
    if plates == "square":
        assert "nearly" in results["stop_detail"]
    assert "broke through" in results["stop_detail"]


def test_the_notched_beam_after_drying_starts_its_test(tmp_path):
    """Case 4, seed 8, at the calibrated values: the hinged loading plate started with
    points of both rates and could not start the crack-opening-controlled test."""
    notch = {"notch_depth": 0.05, "notch_width": 0.002}
    results, events = run(tmp_path, "drying_bending_fe.toml", 8, specimen=notch, **CALIBRATED)
    assert results["peak_force_N"] > 100.0
    bending = events[events["stage"] == "bending"]
    # round-off of the solve that places the plate on a beam carrying its shrinkage
    # stresses (the preload this test was written for was -363 N): 2.1e-7 N, 1.1e-9 of
    # the peak, with the SuiteSparse of Debian 12
    assert abs(bending["force_N"][0]) < 1e-8 * results["peak_force_N"]


def test_a_plate_that_lets_go_under_opening_control_is_said_so(tmp_path):
    """Case 4, seed 2, at the example's values: an avalanche at 10 times the opening of
    the peak springs the beam away from the loading plate. The plate rests at zero
    force while the opening catches up, again and again in the avalanche, until the
    force no longer grows with the opening: the load can no longer hold it. The force
    had fallen below its fraction of the peak by then, so the test ended on its force,
    and the stop says why, not "or the specimen broke through". (Before the plate could
    rest, the first jump already stopped the test: "no load path".)"""
    notch = {"notch_depth": 0.05, "notch_width": 0.002}
    results, events = run(tmp_path, "drying_bending_fe.toml", 2, specimen=notch)
    assert results["stop_reason"] == StopReason.FORCE_FRACTION
    assert "the loading plate has let go of the specimen" in results["stop_detail"]
    assert "broke" not in results["stop_detail"]
    stable = np.asarray(events["stable"]).astype(str) == "True"
    bending = events[(events["stage"] == "bending") & stable]
    assert bending["force_N"].min() > -1e-9 * results["peak_force_N"]


def test_the_sawtooth_notched_beam_after_drying_waits_for_its_crack_opening(tmp_path):
    """Case 4 of the saw-tooth study (one year of drying, the strength calibrated on
    case 1), seed 1: the second tooth of the test, at a beam of the notch tip at 0.10 um
    of opening, let the crack open by itself under the drying's stresses, and holding
    the opening would have needed the plate to pull: the run stopped at 3.7 N, "the
    loading plate has let go". The plate now rests at zero force until the opening
    catches up, and the test runs to its end."""
    notch = {"notch_depth": 0.05, "notch_width": 0.002}
    failure = {  # as the campaign calibrated them, the rotation scaled with the strain
        "critical_strain": 6.741909921830375e-05,
        "critical_rotation": 0.0011236516536383958,
        "law": "sawtooth",
        "fracture_energy": 100.0,
        "teeth": 10,
    }
    results, events = run(
        tmp_path,
        "drying_bending_fe.toml",
        1,
        specimen=notch,
        failure=failure,
        loading={"max_displacement": 1.5e-3},
    )
    assert results["stop_reason"] == StopReason.FORCE_FRACTION
    assert results["peak_force_N"] > 600.0  # 760.6 N
    bending = events[events["stage"] == "bending"]
    assert bending["force_N"].min() > -1e-9 * results["peak_force_N"]
    assert results["energy_balance_error"] < 1e-8


def test_a_beam_broken_through_whose_contacts_cycle_is_over_not_failed(tmp_path):
    """Case 1, seed 6, at the values the reference study's campaign calibrates now: the
    beam breaks through in an avalanche at its peak (3,713 N, 124 breaks at its load),
    then the contact states of its two halves cycle. That stopped as no_convergence, a
    failed run for the report; with the halves no longer carrying the plate (0.016 of
    the stiffness under it at the start) the test is over: no_load_path, on the same
    curve."""
    calibrated = {
        "failure": {
            "critical_strain": 0.00014958006248400594,
            "critical_rotation": 0.002493001041400099,
        },
        "material": {"young_modulus": 34648547493.379364},
    }
    results, events = run(tmp_path, "three_point_bending.toml", 6, **calibrated)
    assert results["stop_reason"] == StopReason.NO_LOAD_PATH
    detail = results["stop_detail"]
    assert "the contact states found no consistent set" in detail and "a cycle" in detail
    assert detail.endswith("kept 0.016 of its stiffness there at the start: no load path is left")
    assert results["peak_force_N"] == pytest.approx(3712.832, abs=1e-3)
