"""A failure law written outside the package plugs into the solver through the protocol
alone: a law of one tooth (the removal at the criterion) gives the brittle results, and
a law with a tooth of its own on each mode softens them as it says."""

import dataclasses
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import pytest

from beamparticle.lattice.contact import ContactLaw
from beamparticle.lattice.failure import FailureCriterion, weibull_factors
from beamparticle.lattice.fracture import FractureSolver
from beamparticle.lattice.laws import BeamEvent, BrittleLaw
from beamparticle.lattice.springs import SpringNetwork
from beamparticle.studies.common import curve_summary
from tests.fracture_helpers import pulled_beam, small_lattice, tension_stage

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


@dataclass(frozen=True)
class ModeToothLaw:
    """A test-only law of two events: a tooth that keeps `ratio` of each mode's
    stiffness and raises the thresholds by `growth`, then the removal."""

    name: ClassVar[str] = "mode_tooth"
    fracture_energy: ClassVar[None] = None
    ratio: tuple[float, float, float] = (0.5, 0.8, 0.6)
    growth: float = 1.5

    def on(self, lattice, criterion):
        return ModeToothBeams(lattice, criterion, self)

    def summary(self, result, rows):
        return {}


class ModeToothBeams(OneToothBeams):
    def __init__(self, lattice, criterion, law):
        super().__init__(lattice.beam_length, criterion)
        self.law, self.tooth = law, np.zeros(lattice.n_beams, dtype=int)

    def start_stage(self, threshold_factor):
        base, factor = self.base.scaled(threshold_factor), self.law.growth**self.tooth
        self.criterion = FailureCriterion(
            base.critical_strain * factor, base.critical_rotation * factor
        )

    def next_event(self, beam):
        return BeamEvent(self.law.ratio if self.tooth[beam] == 0 else 0.0)

    def advance(self, beam, event):
        if not event.removes:
            self.tooth[beam] += 1
            self.criterion.critical_strain[beam] *= self.law.growth
            self.criterion.critical_rotation[beam] *= self.law.growth


def test_a_law_with_a_tooth_per_mode_softens_each_mode_as_it_says():
    law = ModeToothLaw()
    lattice, result = pulled_beam(law)
    assert [k for k in result.kind if k in ("soften", "break")] == ["soften", "break"]
    tooth, broke = (int(np.flatnonzero(result.kind == k)[0]) for k in ("soften", "break"))
    # the tooth at the threshold; the beam pulled along its axis: only its axial mode
    # works, and keeps half its stiffness (the force halves at the tooth's load)
    assert result.beam_strain[tooth] == pytest.approx(EPS_CR, rel=1e-12)
    assert result.force[tooth + 1] == pytest.approx(0.5 * result.force[tooth], rel=1e-12)
    # removed at 1.5 times the threshold, with half its stiffness
    assert result.beam_strain[broke] == pytest.approx(1.5 * EPS_CR, rel=1e-12)
    f_t_area = lattice.beam_modulus * EPS_CR * float(lattice.beam_area[0])
    assert result.force[broke] == pytest.approx(0.5 * 1.5 * f_t_area, rel=1e-12)
    # what the beam gave up: half its axial energy at the tooth, all of it at the end
    energy = 0.5 * f_t_area * EPS_CR * float(lattice.beam_length[0])
    expected = 0.5 * energy + 0.5 * 1.5**2 * energy
    assert result.beam_dissipated_energy == pytest.approx(expected, rel=1e-9)
    assert result.energy_balance_error < 1e-9


def test_a_per_mode_tooth_scales_each_mode_of_the_beam_and_its_measures():
    lattice = small_lattice(length=0.004, height=0.004, cell_size=0.001, seed=1)
    network = SpringNetwork(lattice, ContactLaw(0.3), lattice.n_dofs)
    forces = np.ones(3 * lattice.n_beams)
    strain, rotation = network.beam_measures_of(forces)
    before = network.active_stiffness[0:3].copy()
    network.soften_beams([0], np.array([[0.5, 0.8, 0.6]]))
    np.testing.assert_array_equal(network.active_stiffness[0:3], before * [0.5, 0.8, 0.6])
    # the same forces mean more strain and rotation in the softened modes
    softened = network.beam_measures_of(forces)
    assert softened[0][0] == pytest.approx(strain[0] / 0.5, rel=1e-15)
    assert softened[1][0] == pytest.approx(rotation[0] / 0.6, rel=1e-15)
    np.testing.assert_array_equal(softened[0][1:], strain[1:])
    with pytest.raises(ValueError, match="one per mode"):
        BeamEvent((0.5, 0.0, 0.6))  # no mode goes alone: a removal takes all three
