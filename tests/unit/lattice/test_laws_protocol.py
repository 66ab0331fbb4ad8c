"""A failure law written outside the package plugs into the solver through the protocol
alone: a law of one tooth (the removal at the criterion) gives the brittle results."""

import dataclasses
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import pytest

from beamparticle.lattice.contact import ContactLaw
from beamparticle.lattice.failure import FailureCriterion, weibull_factors
from beamparticle.lattice.fracture import FractureSolver
from beamparticle.lattice.laws import BeamEvent, BrittleLaw
from beamparticle.studies.common import curve_summary
from tests.fracture_helpers import small_lattice, tension_stage

EPS_CR, THETA_CR = 1.2e-4, 2e-3


@dataclass(frozen=True)
class OneToothLaw:
    """A test-only law: every beam has one tooth, its removal at the criterion."""

    name: ClassVar[str] = "one_tooth"
    fracture_energy: ClassVar[None] = None

    def on(self, lattice, criterion):
        return OneToothBeams(lattice.beam_length, criterion)

    def summary(self, result, rows):
        return {"n_last_teeth": int(np.count_nonzero(rows & (result.kind == "break")))}


class OneToothBeams:
    """Its state: the thresholds only; the index of a state from its deformation."""

    def __init__(self, length, criterion):
        self.length, self.base, self.criterion = length, criterion, criterion

    def start_stage(self, threshold_factor):
        self.criterion = self.base.scaled(threshold_factor)

    def next_event(self, beam):
        return BeamEvent(0.0)

    def advance(self, beam, event):
        pass

    def state(self):
        return None

    def failure_index(self, deformation, state=None):
        return self.criterion.index(
            deformation[0::3] / self.length, -np.sqrt(2) * deformation[2::3]
        )


def run(failure_law):
    """A 20 x 10 mm specimen (1 mm cells, scattered thresholds) pulled until it cracks
    (under thresholds 1.5 times higher in the second stage), then pushed back to close
    its cracks."""
    lattice = small_lattice(seed=0)
    factors = weibull_factors(lattice.n_beams, 6.0, rng=np.random.default_rng(1))
    criterion = FailureCriterion(EPS_CR * factors, THETA_CR * factors)
    stages = [
        tension_stage(lattice, 1.2e-6, name="first"),
        dataclasses.replace(tension_stage(lattice, 5e-6, name="second"), threshold_factor=1.5),
        tension_stage(lattice, 6e-6, name="back", rate_sign=-1.0),
    ]
    solver = FractureSolver(lattice, criterion, ContactLaw(0.3), failure_law=failure_law)
    return solver.run(stages)


@pytest.fixture(scope="module")
def results():
    return run(BrittleLaw()), run(OneToothLaw())


def test_a_law_of_one_tooth_gives_the_brittle_results(results):
    brittle, one_tooth = results
    assert np.count_nonzero(brittle.kind == "break") > 20
    assert np.count_nonzero(brittle.kind == "contact") > 0
    assert np.count_nonzero(brittle.broken_stage == "second") > 0
    for name in (
        "stage",
        "kind",
        "beam",
        "load",
        "force",
        "strain_term",
        "rotation_term",
        "stored_energy",
        "released_energy",
        "friction_dissipation",
        "broken_order",
        "intact",
        "displacement_field",
        "contact_status",
    ):
        np.testing.assert_array_equal(getattr(one_tooth, name), getattr(brittle, name), name)
    assert one_tooth.stop_reason == brittle.stop_reason
    # the index of the states kept (stage ends, peaks): the same up to round-off (this
    # law reads the deformation, the brittle law the forces)
    for states in ("stage_ends", "peak_states"):
        for stage, end in getattr(brittle, states).items():
            other = getattr(one_tooth, states)[stage]
            np.testing.assert_allclose(other.failure_index, end.failure_index, rtol=1e-12)


def test_the_law_says_what_the_summary_records(results):
    brittle, one_tooth = results
    law_keys = curve_summary(one_tooth, "second", failure_law=OneToothLaw())
    plain = curve_summary(brittle, "second", failure_law=BrittleLaw())
    assert law_keys.pop("n_last_teeth") == plain["n_broken_second"] > 0
    assert law_keys == plain
