"""The event-driven solver against a plain refactorise-and-resolve reference."""

import numpy as np
import pytest
import scipy.sparse as sp

from beamparticle.lattice.assembly import beam_response, stiffness_matrix
from beamparticle.lattice.backends import SingularMatrixError, available_backends
from beamparticle.lattice.contact import ContactLaw
from beamparticle.lattice.failure import FailureCriterion
from beamparticle.lattice.fracture import FractureOptions, FractureSolver
from beamparticle.lattice.laws import SawtoothLaw
from beamparticle.lattice.statics import Constraints, solve_static
from tests.fracture_helpers import small_lattice, tension_dofs, tension_stage

EPS_CR, THETA_CR = 1.2e-4, 2e-3


def next_beam(response, critical_strain, critical_rotation, intact, lam, end):
    """The beam that fails next and the load it fails at, or None before `end`.

    Without eigenstrain a beam's index is P(lam) = (lam <e1>+ / eps_cr)^2 + lam |r1| /
    theta_cr: the most critical beam if some has P >= 1 at `lam`, else the smallest root
    of P = 1.
    """
    a = (np.maximum(response.strain, 0) / critical_strain) ** 2
    b = np.abs(response.rotation) / critical_rotation
    with np.errstate(divide="ignore", invalid="ignore"):
        root = np.where(
            a > 0, (-b + np.sqrt(b * b + 4 * a)) / (2 * a), np.where(b > 0, 1 / b, np.inf)
        )
    index = a * lam**2 + b * lam
    index[~intact] = -1
    root[~intact] = np.inf
    if index.max() >= 1:
        return int(np.argmax(index)), lam
    beam = int(np.argmin(root))
    return None if root[beam] > end else (beam, float(root[beam]))


def brute_force(lattice, end):
    """Break beams one by one, refactorising and solving from scratch each time.

    Without eigenstrain the response of a state is proportional to the load parameter:
    u = lam u1. A beam's index is P(lam) = (lam <e1>+ / eps_cr)^2 + lam |r1| / theta_cr.
    While some beam has P >= 1 at the current lam, the most critical breaks; otherwise lam
    grows to the smallest root of P = 1.
    """
    prescribed, rate, force_weights, _ = tension_dofs(lattice)
    intact = np.ones(lattice.n_beams, dtype=bool)
    lam, events = 0.0, []
    while True:
        K = stiffness_matrix(lattice, intact=intact)
        try:
            unit = solve_static(K, np.zeros(lattice.n_dofs), Constraints(prescribed, rate))
        except SingularMatrixError:
            return events, "mechanism"
        response = beam_response(lattice, unit.displacement)
        found = next_beam(response, EPS_CR, THETA_CR, intact, lam, end)
        if found is None:
            return events, "end"
        beam, lam = found
        force = lam * float(force_weights[prescribed] @ unit.reaction[prescribed])
        events.append((lam, force, beam))
        intact[beam] = False


@pytest.mark.parametrize("backend", available_backends())
def test_solver_matches_brute_force(backend):
    lattice = small_lattice(length=0.016, height=0.008, cell_size=0.001, seed=2)
    end = 6e-6
    # a contact of vanishing stiffness: broken facets carry nothing, as in the reference
    law = ContactLaw(0.3, normal_stiffness_factor=1e-12, tangential_stiffness_factor=1e-12)
    solver = FractureSolver(
        lattice, FailureCriterion(EPS_CR, THETA_CR), law, options=FractureOptions(backend=backend)
    )
    result = solver.run([tension_stage(lattice, end)])
    reference, _ = brute_force(lattice, end)
    breaks = result.kind == "break"
    assert len(reference) > 20, "the test must cover a long sequence of breaks"
    n = min(len(reference), int(breaks.sum()))
    assert n >= len(reference) - 1
    np.testing.assert_array_equal(result.beam[breaks][:n], [e[2] for e in reference[:n]])
    np.testing.assert_allclose(result.load[breaks][:n], [e[0] for e in reference[:n]], rtol=1e-9)
    np.testing.assert_allclose(
        result.force[breaks][:n],
        [e[1] for e in reference[:n]],
        rtol=1e-8,
        atol=1e-8 * max(abs(e[1]) for e in reference),
    )


def test_released_energy_equals_beam_energy_plus_relaxation():
    """At a break under fixed displacement: release = e_beam + 1/2 du^T K' du (no contact)."""
    lattice = small_lattice(length=0.016, height=0.008, cell_size=0.001, seed=2)
    law = ContactLaw(0.3, normal_stiffness_factor=1e-12, tangential_stiffness_factor=1e-12)
    solver = FractureSolver(lattice, FailureCriterion(EPS_CR, THETA_CR), law)
    result = solver.run([tension_stage(lattice, 6e-6)])
    prescribed, rate, _, _ = tension_dofs(lattice)
    first = np.flatnonzero(result.kind == "break")[0]
    lam = result.load[first]
    intact = np.ones(lattice.n_beams, dtype=bool)
    K = stiffness_matrix(lattice, intact=intact)
    before = solve_static(K, np.zeros(lattice.n_dofs), Constraints(prescribed, lam * rate))
    intact[result.beam[first]] = False
    K_after = stiffness_matrix(lattice, intact=intact)
    after = solve_static(K_after, np.zeros(lattice.n_dofs), Constraints(prescribed, lam * rate))
    u0, u1 = before.displacement, after.displacement
    beam_energy = 0.5 * u0 @ (K - K_after) @ u0
    relaxation = 0.5 * (u0 - u1) @ K_after @ (u0 - u1)
    # the release of a break is booked by the next recorded event (a break of the same
    # cascade or a later one)
    released = result.released_energy[first + 1] - result.released_energy[first]
    assert released == pytest.approx(beam_energy + relaxation, rel=1e-8)
    assert relaxation > 0.01 * beam_energy  # the redistribution is not negligible


def brute_force_sawtooth(lattice, end, teeth):
    """The saw-tooth law by refactorising and solving from scratch at every event.

    Beam ``b`` at tooth ``k`` has the stiffness ``r_k k_0`` and the thresholds ``x_k``
    times the intact beam's; at ``P = 1`` it drops a tooth, or breaks at the last.
    Returns the events ``(lam, force, beam, kind)``.
    """
    prescribed, rate, force_weights, _ = tension_dofs(lattice)
    x, r = teeth.threshold_ratio, teeth.stiffness_ratio
    beams = np.arange(lattice.n_beams)
    tooth = np.zeros(lattice.n_beams, dtype=int)
    intact = np.ones(lattice.n_beams, dtype=bool)
    operator = lattice.mode_operator
    lam, events = 0.0, []
    while True:
        ratio = np.where(intact, r[beams, np.minimum(tooth, teeth.count - 1)], 0.0)
        weights = (lattice.mode_stiffness * ratio[:, None]).ravel()
        K = (operator.T @ sp.diags(weights) @ operator).tocsc()
        try:
            unit = solve_static(K, np.zeros(lattice.n_dofs), Constraints(prescribed, rate))
        except SingularMatrixError:
            return events
        response = beam_response(lattice, unit.displacement)
        growth = x[beams, np.minimum(tooth, teeth.count - 1)]
        found = next_beam(response, EPS_CR * growth, THETA_CR * growth, intact, lam, end)
        if found is None:
            return events
        beam, lam = found
        force = lam * float(force_weights[prescribed] @ unit.reaction[prescribed])
        last = tooth[beam] == teeth.count - 1
        events.append((lam, force, beam, "break" if last else "soften"))
        if last:
            intact[beam] = False
        else:
            tooth[beam] += 1


@pytest.mark.parametrize("backend", available_backends())
def test_sawtooth_solver_matches_brute_force(backend):
    lattice = small_lattice(length=0.016, height=0.008, cell_size=0.001, seed=2)
    end = 2e-5
    law = ContactLaw(0.3, normal_stiffness_factor=1e-12, tangential_stiffness_factor=1e-12)
    softening = SawtoothLaw(5.0, teeth=4)
    teeth = softening.teeth_of(lattice.beam_modulus, lattice.beam_length, EPS_CR)
    solver = FractureSolver(
        lattice,
        FailureCriterion(EPS_CR, THETA_CR),
        law,
        failure_law=softening,
        options=FractureOptions(backend=backend),
    )
    result = solver.run([tension_stage(lattice, end)])
    reference = brute_force_sawtooth(lattice, end, teeth)
    events = np.isin(result.kind, ["break", "soften"])
    kinds = [e[3] for e in reference]
    assert kinds.count("soften") > 30 and kinds.count("break") > 5, "a long sequence of both"
    n = min(len(reference), int(events.sum()))
    assert n >= len(reference) - 1
    np.testing.assert_array_equal(result.beam[events][:n], [e[2] for e in reference[:n]])
    np.testing.assert_array_equal(result.kind[events][:n], kinds[:n])
    np.testing.assert_allclose(result.load[events][:n], [e[0] for e in reference[:n]], rtol=1e-9)
    np.testing.assert_allclose(
        result.force[events][:n],
        [e[1] for e in reference[:n]],
        rtol=1e-8,
        atol=1e-8 * max(abs(e[1]) for e in reference),
    )
    assert result.energy_balance_error < 1e-9
