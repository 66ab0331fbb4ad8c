"""Three-point bending with the lattice: energy balance, notch, shrinkage, reproducibility."""

import dataclasses

import numpy as np
import pytest

from beamparticle.coupling.shrinkage import beam_eigenstrain, drying_profile_shrinkage
from beamparticle.geometry.specimen import BendingLayout, Specimen
from beamparticle.lattice.backends import available_backends
from beamparticle.lattice.bending import LatticeBendingLoading, run_lattice_bending
from beamparticle.lattice.calibration import calibrate
from beamparticle.lattice.contact import ContactLaw
from beamparticle.lattice.failure import FailureCriterion
from beamparticle.lattice.fracture import FractureOptions
from beamparticle.lattice.model import build_lattice
from beamparticle.stopping import StopReason

PROPS = calibrate(34e9, 0.2)
BEAM = Specimen(length=0.24, height=0.06, thickness=0.1)
NOTCHED = dataclasses.replace(BEAM, notch_depth=0.03, notch_width=0.003)
SUPPORTS = BendingLayout(span=0.2, plate_width=0.012)
LOADING = LatticeBendingLoading(max_displacement=2e-4, stop_force_fraction=0.1)
CRITERION = FailureCriterion(1.2e-4, 2e-3)


def beam_lattice(seed=3, cell_size=0.003):
    return build_lattice(
        BEAM,
        cell_size,
        rng=np.random.default_rng(seed),
        beam_modulus=PROPS.beam_modulus,
        inertia_factor=PROPS.inertia_factor,
    )


@pytest.fixture(scope="module")
def lattice():
    return beam_lattice()


def bend(lattice, specimen=BEAM, *, shrinkage=None, backend="auto", mu=0.3):
    return run_lattice_bending(
        lattice,
        specimen,
        SUPPORTS,
        LOADING,
        CRITERION,
        ContactLaw(mu),
        beam_eigenstrain=None if shrinkage is None else beam_eigenstrain(lattice, shrinkage),
        options=FractureOptions(backend=backend),
    )


def drying_profile(lattice, surface=-6e-4):
    field = drying_profile_shrinkage(BEAM, surface_strain=surface, penetration_depth=0.003)
    return field(lattice.positions)


def test_unnotched_response_elastic_stiffness_and_energy(lattice):
    result, _ = bend(lattice)
    rows = result.of_stage("bending")
    assert result.stop_reason == StopReason.FORCE_FRACTION
    # initial stiffness: Euler-Bernoulli with shear (Timoshenko) within 10 %
    E, nu, b, h, L = 34e9, 0.2, 0.1, 0.06, 0.2
    inertia = b * h**3 / 12
    flexibility = L**3 / (48 * E * inertia) + L / (4 * (5 / 6) * E / (2 * (1 + nu)) * b * h)
    stiffness = result.force[rows][1] / result.displacement[rows][1]
    assert stiffness * flexibility == pytest.approx(1.0, rel=0.10)
    assert result.energy_balance_error < 0.01
    # the elastic limit: the first beam breaks when the nominal strain of the bottom
    # fibre, sigma / E with sigma = 3 F L / (2 b h^2), reaches eps_cr, to within the
    # beam-strain scatter of a random lattice and the lowest beams lying half a cell
    # above the face (seeds 1-6: 0.90-1.13)
    elastic = 1.2e-4 * E
    nominal = 3 * result.force[rows] * L / (2 * b * h**2)
    first = np.flatnonzero(result.kind[rows] == "break")[0]
    assert nominal[first] / elastic == pytest.approx(1.0, abs=0.2)
    # the peak: beyond the elastic limit by the cracking before it (a discrete lattice
    # of 20 cells over the depth), never by more than half of it (seeds 1-6: 1.17-1.24)
    assert nominal[first] <= nominal.max() < 1.5 * elastic


def test_energy_balance_with_shrinkage_contact_and_friction(lattice):
    result, _ = bend(lattice, shrinkage=drying_profile(lattice), mu=0.5)
    assert np.count_nonzero(result.broken_stage == "shrinkage") > 10
    assert result.work_eigenstrain[-1] > 0
    assert result.energy_balance_error < 0.01
    work = result.work_external + result.work_eigenstrain
    np.testing.assert_allclose(
        work,
        result.stored_energy + result.released_energy + result.friction_dissipation,
        rtol=0,
        atol=0.01 * np.abs(work).max(),
    )


def test_shrinkage_cracks_the_dried_faces_only(lattice):
    result, _ = bend(lattice, shrinkage=drying_profile(lattice))
    shrinkage_breaks = result.broken_order[result.broken_stage == "shrinkage"]
    y = lattice.positions[lattice.beam_cells[shrinkage_breaks]].mean(axis=1)[:, 1]
    distance = np.minimum(y, BEAM.height - y)
    assert shrinkage_breaks.size > 10
    assert np.all(distance < 0.25 * BEAM.height)
    # both dried faces crack
    assert np.any(y < 0.25 * BEAM.height) and np.any(y > 0.75 * BEAM.height)


def test_uniform_shrinkage_breaks_nothing(lattice):
    uniform = np.full(lattice.n_cells, -5e-4)
    result, _ = bend(lattice, shrinkage=uniform)
    assert np.count_nonzero(result.broken_stage == "shrinkage") == 0
    rows = result.of_stage("shrinkage")
    assert np.abs(result.stored_energy[rows]).max() < 1e-9 * result.stored_energy.max()
    # the same bending curve as without shrinkage (a free contraction changes nothing)
    plain, _ = bend(lattice)
    a, b = result.of_stage("bending"), plain.of_stage("bending")
    np.testing.assert_allclose(
        result.force[a][:20], plain.force[b][:20], rtol=1e-6, atol=1e-9 * plain.force.max()
    )


def test_notched_beam_cracks_from_the_notch_tip_with_a_lower_peak(lattice):
    plain, _ = bend(lattice)
    notched, setup = bend(lattice, NOTCHED)
    assert notched.force.max() < 0.8 * plain.force.max()
    first = notched.broken_order[:5]
    centre = lattice.positions[lattice.beam_cells[first]].mean(axis=1)
    tip = np.array([NOTCHED.notch_centre, NOTCHED.notch_depth])
    assert np.all(np.linalg.norm(centre - tip, axis=1) < 3 * 0.003)
    # no beam crosses the notch once it is cut
    assert not np.any(notched.intact[setup.notch_beams])


@pytest.mark.parametrize("backend", available_backends())
def test_same_seed_same_curve_bit_for_bit(backend):
    # the SuperLU backend counts the cost of its corrections (no timing): its
    # refactorisations, hence its bits, do not depend on the load of the machine
    a, _ = bend(beam_lattice(seed=5), backend=backend)
    b, _ = bend(beam_lattice(seed=5), backend=backend)
    np.testing.assert_array_equal(a.force, b.force)
    np.testing.assert_array_equal(a.broken_order, b.broken_order)
    c, _ = bend(beam_lattice(seed=6))
    assert not np.array_equal(a.force[:10], c.force[:10])


@pytest.mark.skipif(len(available_backends()) < 2, reason="CHOLMOD not installed")
@pytest.mark.parametrize("shrinkage", [False, True])
def test_backends_give_the_same_curve(lattice, shrinkage):
    field = drying_profile(lattice) if shrinkage else None
    a, _ = bend(lattice, shrinkage=field, backend="cholmod")
    b, _ = bend(lattice, shrinkage=field, backend="superlu")
    np.testing.assert_array_equal(a.broken_order, b.broken_order)
    np.testing.assert_allclose(a.force, b.force, rtol=1e-8, atol=1e-8 * a.force.max())
    np.testing.assert_allclose(
        a.displacement, b.displacement, rtol=1e-8, atol=1e-8 * a.displacement.max()
    )


def test_contact_states_that_come_back_stop_the_run(lattice, monkeypatch):
    """The rule that ends a cycle of contact switches at one load, its wiring: allowed
    no state at all (-1 returns), the first switch stops the test (no_convergence,
    saying so) with the curve so far kept; at the default the same test runs on."""
    from beamparticle.lattice import fracture

    full, _ = bend(lattice)
    assert "a cycle" not in full.stop_detail
    monkeypatch.setattr(fracture, "_CYCLE_RETURNS", -1)
    result, _ = bend(lattice)
    assert result.stop_reason == StopReason.NO_CONVERGENCE
    assert "came back to the same states" in result.stop_detail
    assert len(result.force) <= len(full.force)
    n = len(result.force) - 1
    np.testing.assert_array_equal(result.force[:n], full.force[:n])
    assert result.energy_balance_error < 0.01
