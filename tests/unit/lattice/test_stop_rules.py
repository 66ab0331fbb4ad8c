"""When a loading test is over: the force-fraction rule, the stop on a free motion and
the stop where no next state is found."""

import dataclasses

import numpy as np
import pytest

from beamparticle.lattice.backends import SingularMatrixError
from beamparticle.lattice.mechanisms import NoLoadPathError
from beamparticle.lattice.stages import Event, Stage
from beamparticle.lattice.stop_rules import (
    Peak,
    force_fraction_end,
    stop_on_free_motion,
    stop_without_convergence,
)
from beamparticle.stopping import StopReason

#: a loading test that stops below 0.1 of its peak, from 1.5 times the peak's load on
TEST = Stage("bending", np.zeros(0, dtype=int), stop_force_fraction=0.1, post_peak_factor=1.5)
PEAK = Peak(force=1000.0, load=1e-4)


def ends(force, lam, *, broke=True, path_start=1e7, resists=False, stiffness=0.0, stage=TEST):
    asked = []

    def path():
        asked.append(True)
        return stiffness

    detail = force_fraction_end(
        stage,
        PEAK,
        force,
        lam,
        broke=broke,
        path_start=path_start,
        plate_resists=lambda: resists,
        path_stiffness=path,
    )
    return detail, bool(asked)


def test_the_test_ends_past_the_peak_below_the_fraction_with_no_load_path():
    detail, asked = ends(50.0, 2e-4)
    assert asked
    assert detail.startswith("past the peak (1000 N at load 0.0001), the force fell to 50 N")
    assert detail.endswith("kept 0 of its stiffness there at the start: no load path is left")


@pytest.mark.parametrize(
    "force, lam, broke",
    [
        (150.0, 2e-4, True),  # above the fraction
        (50.0, 1.4e-4, True),  # before 1.5 times the load of the peak: a spurious peak
        (50.0, 2e-4, False),  # nothing broke
    ],
)
def test_the_test_goes_on_before_the_rule_applies(force, lam, broke):
    detail, asked = ends(force, lam, broke=broke)
    assert detail is None and not asked  # the load path is not measured


def test_the_test_goes_on_while_the_specimen_can_still_carry_the_plate():
    # the plate bears on a specimen that resists again
    assert ends(50.0, 2e-4, resists=True) == (None, False)
    # the plate let go, but the specimen under it keeps 20 % of its stiffness
    assert ends(50.0, 2e-4, stiffness=2e6) == (None, True)
    # 5 % is not enough
    detail, _ = ends(50.0, 2e-4, stiffness=5e5)
    assert "kept 0.05 of its stiffness" in detail


def test_without_a_plate_the_force_alone_decides():
    detail, asked = ends(50.0, 2e-4, path_start=None)
    assert detail.endswith("at load 0.0002") and not asked


def test_a_zero_fraction_never_ends_the_test():
    stage = dataclasses.replace(TEST, stop_force_fraction=0.0)
    assert ends(0.0, 1.0, stage=stage) == (None, False)


def event(force, load, stage="bending"):
    """A recorded break at `force` (N) and `load`; the rest does not matter here."""
    values = {field.name: 0.0 for field in dataclasses.fields(Event)}
    values.update(stage=stage, kind="break", load=load, force=force, stable=True)
    return Event(**values)


def test_a_free_plate_past_the_peak_is_no_load_path():
    error = NoLoadPathError("at load 0.0002 the loading plate ..., it can move freely")
    reason, detail = stop_on_free_motion(
        TEST, PEAK, event(600.0, 2e-4), broke_here=True, error=error
    )
    assert reason == StopReason.NO_LOAD_PATH
    assert detail == f"past the peak (1000 N at load 0.0001), {error}"


def test_a_free_motion_after_the_force_fell_is_the_force_fraction_stop():
    error = NoLoadPathError("the specimen broke through")
    reason, detail = stop_on_free_motion(
        TEST, PEAK, event(50.0, 2e-4), broke_here=True, error=error
    )
    assert reason == StopReason.FORCE_FRACTION
    assert detail.endswith("; then the specimen broke through")


@pytest.mark.parametrize(
    "stage, broke_here, error",
    [
        (TEST, True, SingularMatrixError("a part of the specimen broke free")),  # not the load
        (TEST, False, NoLoadPathError("x")),  # no break in this stage
        (dataclasses.replace(TEST, eigen_rate=1.0), True, NoLoadPathError("x")),  # shrinkage
        (dataclasses.replace(TEST, body_rate=1.0), True, NoLoadPathError("x")),  # the weight
    ],
)
def test_other_free_motions_are_mechanisms(stage, broke_here, error):
    reason, detail = stop_on_free_motion(
        stage, PEAK, event(600.0, 2e-4), broke_here=broke_here, error=error
    )
    assert reason == StopReason.MECHANISM
    assert detail == f"in stage bending: {error}"


LOADING = dataclasses.replace(TEST, load_body=2)  # a bending test, its plate body 2
CYCLE = "the contact states found no consistent set at load 0.0001 (a cycle)"


def unconverged(*, stiffness, stage=LOADING, broke_here=True, path_start=1e7, peak=PEAK):
    asked = []

    def path():
        asked.append(True)
        return stiffness

    stop = stop_without_convergence(
        stage,
        peak,
        broke_here=broke_here,
        path_start=path_start,
        path_stiffness=path,
        why=CYCLE,
    )
    return stop, bool(asked)


def test_a_test_that_finds_no_next_state_after_breaking_through_is_over():
    # the specimen under the plate kept 0.016 of its stiffness: no load path is left
    (reason, detail), asked = unconverged(stiffness=1.6e5)
    assert asked and reason == StopReason.NO_LOAD_PATH
    assert detail == (
        f"past the peak (1000 N at load 0.0001), {CYCLE}; under the loading plate the "
        "specimen kept 0.016 of its stiffness there at the start: no load path is left"
    )


@pytest.mark.parametrize(
    "case, changes, measured",
    [
        ("the beam under the plate still carries it", {"stiffness": 2e6}, True),
        ("no break in the stage", {"broke_here": False}, False),
        ("no peak yet", {"peak": Peak()}, False),
        ("no load path measured at the start", {"path_start": None}, False),
        ("the shrinkage stage", {"stage": dataclasses.replace(LOADING, eigen_rate=1.0)}, False),
        ("the weight laid on", {"stage": dataclasses.replace(LOADING, body_rate=1.0)}, False),
        ("no loading plate", {"stage": TEST}, False),
    ],
)
def test_any_other_run_that_finds_no_next_state_has_failed(case, changes, measured):
    (reason, detail), asked = unconverged(**{"stiffness": 0.0, **changes})
    assert (reason, detail) == (StopReason.NO_CONVERGENCE, CYCLE), case
    assert asked == measured, case
