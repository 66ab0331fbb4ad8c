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
    """Case 4, seed 2, at the example's values: an avalanche at 5 times the opening of
    the peak springs the beam away from the loading plate, and the load can no longer
    hold the crack opening. The stop says that, not "or the specimen broke through"."""
    notch = {"notch_depth": 0.05, "notch_width": 0.002}
    results, events = run(tmp_path, "drying_bending_fe.toml", 2, specimen=notch)
    assert results["stop_reason"] == StopReason.NO_LOAD_PATH
    assert "the loading plate has let go of the specimen" in results["stop_detail"]
    assert "broke" not in results["stop_detail"]
