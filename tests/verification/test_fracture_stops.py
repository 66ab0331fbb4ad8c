"""The fracture solver stops cleanly and keeps its results."""

from dataclasses import dataclass

import numpy as np

from beamparticle.lattice import fracture
from beamparticle.lattice.contact import ContactLaw
from beamparticle.lattice.failure import FailureCriterion
from beamparticle.lattice.fracture import FractureOptions, FractureSolver, Stage
from beamparticle.lattice.model import dof
from beamparticle.lattice.springs import Foundation
from beamparticle.stopping import StopReason
from tests.fracture_helpers import small_lattice, tension_stage

CRITERION = FailureCriterion(1.2e-4, 2e-3)


@dataclass(frozen=True)
class Pulled:
    """A 16 x 8 mm specimen pulled at its right face, held laterally at one cell of its
    left face: its right face's cells, the tension stage's DOFs, rates, force measure."""

    lattice: object
    right: np.ndarray
    prescribed: np.ndarray
    rate: np.ndarray
    force: np.ndarray

    def tension(self) -> Stage:
        return Stage("tension", self.prescribed, self.rate, end=2e-5, force_measure=self.force)


def pulled_at_its_right_face() -> Pulled:
    lattice = small_lattice(length=0.016, height=0.008, cell_size=0.001, seed=2)
    left, right = lattice.face_cells("left"), lattice.face_cells("right")
    prescribed = np.r_[dof(left, "ux"), dof(right, "ux"), dof(left[:1], "uy")]
    rate = np.r_[np.zeros(len(left)), np.ones(len(right)), 0.0]
    force = np.zeros(lattice.n_dofs)
    force[dof(right, "ux")] = 1.0
    return Pulled(lattice, right, prescribed, rate, force)


def test_a_loaded_part_broken_free_ends_the_test_and_keeps_the_curve():
    """Only the left face is held laterally: once cracked through, the loaded right part
    is free, and no load path is left (also without a stop on the force)."""
    pulled = pulled_at_its_right_face()
    result = FractureSolver(pulled.lattice, CRITERION, ContactLaw(0.3)).run([pulled.tension()])
    assert result.stop_reason == StopReason.NO_LOAD_PATH
    # the detail names what can move: the right part, free to move vertically
    assert (
        "can move freely" in result.stop_detail and "free to move in 1 way" in result.stop_detail
    )
    assert result.force.max() > 0 and len(result.broken_order) > 10
    assert result.energy_balance_error < 1e-8


def test_displacement_limit_and_force_fraction_stops():
    lattice = small_lattice(length=0.016, height=0.008, cell_size=0.001, seed=2)
    short = FractureSolver(lattice, CRITERION, ContactLaw(0.3)).run([tension_stage(lattice, 1e-6)])
    assert short.stop_reason == StopReason.MAX_DISPLACEMENT
    assert short.kind[-1] == "end" and np.isclose(short.load[-1], 1e-6)
    stopped = FractureSolver(lattice, CRITERION, ContactLaw(0.3)).run(
        [tension_stage(lattice, 2e-5, stop=0.2)]
    )
    assert stopped.stop_reason == StopReason.FORCE_FRACTION
    assert "below 0.2 of the peak" in stopped.stop_detail
    assert stopped.force[-1] < 0.2 * stopped.force.max()
    # only past the peak: at 1.5 times the load parameter of the largest force
    peak = np.argmax(stopped.force)
    assert stopped.load[-1] >= 1.5 * stopped.load[peak]
    # with a zero fraction the run never stops on the force
    never = FractureSolver(lattice, CRITERION, ContactLaw(0.3)).run(
        [tension_stage(lattice, 2e-5, stop=0.0)]
    )
    assert never.stop_reason == StopReason.MAX_DISPLACEMENT


def test_event_limit():
    lattice = small_lattice(length=0.016, height=0.008, cell_size=0.001, seed=2)
    result = FractureSolver(
        lattice, CRITERION, ContactLaw(0.3), options=FractureOptions(max_events=10)
    ).run([tension_stage(lattice, 2e-5)])
    assert result.stop_reason == StopReason.MAX_EVENTS
    assert len(result.force) == 10


def test_a_part_held_only_by_a_soft_spring_is_a_free_motion_not_a_state(monkeypatch):
    """As the first test, but the right face also hangs on soft vertical springs (1 N/m a
    cell, far above the pivot test) and the cells weigh 10 mN: once cracked through, the
    right part would sag 8 cm under its weight. No small-displacement state moves a cell
    by the specimen's depth: the run stops there, naming the part, as for a free
    motion."""
    pulled = pulled_at_its_right_face()
    lattice, right = pulled.lattice, pulled.right
    weight = np.zeros(lattice.n_dofs)
    weight[dof(np.arange(lattice.n_cells), "uy")] = -0.01
    stages = [
        Stage("weight", pulled.prescribed, 0.0, body_rate=1.0, end=1.0),
        pulled.tension(),
    ]

    def run():
        return FractureSolver(
            lattice,
            CRITERION,
            ContactLaw(0.3),
            foundation=Foundation(dof(right, "uy"), 1.0),
            body_force=weight,
        ).run(stages)

    result = run()
    assert result.stop_reason == StopReason.NO_LOAD_PATH
    assert "nearly (a state moved it further than the lattice's smallest side)" in (
        result.stop_detail
    )
    assert "1 piece(s)" in result.stop_detail and "it can move freely" in result.stop_detail
    assert result.force.max() > 0 and len(result.broken_order) > 10
    assert np.abs(result.displacement_field[dof(right, "uy")]).max() < 0.008
    # without the bound, the sagging part is taken for a state: beams break in it until
    # a small fragment comes loose, and the test ends on a false "mechanism"
    monkeypatch.setattr(fracture, "_NEAR_MECHANISM_DISPLACEMENT", np.inf)
    unbounded = run()
    assert unbounded.stop_reason == StopReason.MECHANISM
    assert "a part of the specimen broke free" in unbounded.stop_detail
    assert unbounded.load[-1] == result.load[-1] and len(unbounded.kind) > len(result.kind)
