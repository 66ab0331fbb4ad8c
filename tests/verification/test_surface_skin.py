"""The drying skin on its foundation: a free skin stays stress-free, a bonded one cracks
where the closed form of its far field says (see :mod:`beamparticle.lattice.skin`)."""

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.optimize import curve_fit
from scipy.sparse.csgraph import connected_components

from beamparticle.geometry.specimen import Specimen
from beamparticle.lattice.assembly import beam_response
from beamparticle.lattice.calibration import calibrate
from beamparticle.lattice.contact import ContactLaw
from beamparticle.lattice.failure import FailureCriterion
from beamparticle.lattice.model import build_lattice
from beamparticle.lattice.skin import (
    SkinRestraint,
    far_field_onset,
    run_skin,
    shear_lag_length,
    shear_lag_stiffness,
)
from beamparticle.lattice.springs import Foundation, SpringNetwork
from tests.fracture_helpers import skin_lattice

E, NU = 34e9, 0.2
SKIN_DEPTH = 0.002
LAW = ContactLaw(0.3)


def scattered(lattice, seed=2):
    return FailureCriterion(1.2e-4, 2e-3).with_scatter(
        lattice.n_beams, 8.0, rng=np.random.default_rng(seed)
    )


def edge_distance(lattice, points):
    xmin, ymin, xmax, ymax = lattice.specimen.bounds
    x, y = points[:, 0], points[:, 1]
    return np.minimum.reduce([x - xmin, xmax - x, y - ymin, ymax - y])


def pieces(lattice, intact):
    cells = lattice.beam_cells[intact]
    graph = sp.coo_matrix(
        (np.ones(len(cells)), (cells[:, 0], cells[:, 1])), shape=(lattice.n_cells,) * 2
    )
    return connected_components(graph, directed=False)[0]


def test_a_free_skin_with_free_edges_shrinks_without_stress():
    lattice = skin_lattice()
    criterion = scattered(lattice)
    strain = -10 * far_field_onset(criterion)  # ten times what would crack a bonded skin
    eigenstrain = np.full(lattice.n_beams, strain)
    result = run_skin(lattice, criterion, LAW, SkinRestraint(0.0), eigenstrain)
    assert np.count_nonzero(result.kind == "break") == 0 and result.intact.all()
    response = beam_response(
        lattice, result.displacement_field[: lattice.n_dofs], beam_eigenstrain=eigenstrain
    )
    assert np.abs(response.mechanical_strain).max() < 1e-10 * abs(strain)
    assert np.abs(response.rotation).max() < 1e-10 * abs(strain)
    # it did shrink: the patch contracted by the eigenstrain
    u = result.displacement_field[: lattice.n_dofs].reshape(-1, 3)
    width = np.ptp(lattice.positions[:, 0] + u[:, 0])
    assert width == pytest.approx(np.ptp(lattice.positions[:, 0]) * (1 + strain), rel=1e-9)


@pytest.mark.parametrize(("young", "poisson"), [(34e9, 0.2), (20e9, 0.15), (40e9, 0.25)])
def test_the_lattice_biaxial_modulus_is_the_beam_modulus(young, poisson):
    """The closed form of the far-field stress: an equibiaxial affine strain is the
    lattice's equilibrium, so its stress is ``E_b eps``: the calibrated beam modulus is
    the biaxial modulus ``E / (1 - nu)`` of the homogenised lattice."""
    assert calibrate(young, poisson).beam_modulus == pytest.approx(young / (1 - poisson), rel=0.01)


def test_a_bonded_skin_cracks_at_the_far_field_threshold_and_forms_a_network():
    lattice = skin_lattice()
    criterion = scattered(lattice)
    k = shear_lag_stiffness(E, NU, SKIN_DEPTH)
    onset = far_field_onset(criterion)
    eigenstrain = np.full(lattice.n_beams, -onset)  # multiplier 1: the onset
    restraint = SkinRestraint(k)
    # below 0.9 times the onset nothing breaks; the far field is at the closed form
    below = run_skin(lattice, criterion, LAW, restraint, eigenstrain, increments=[0.9])
    assert np.count_nonzero(below.kind == "break") == 0
    response = beam_response(
        lattice, below.displacement_field[: lattice.n_dofs], beam_eigenstrain=0.9 * eigenstrain
    )
    middle = lattice.positions[lattice.beam_cells].mean(axis=1)
    far = edge_distance(lattice, middle) > 5 * shear_lag_length(
        lattice.beam_modulus, SKIN_DEPTH, k
    )
    assert far.sum() > 50
    np.testing.assert_allclose(response.mechanical_strain[far], 0.9 * onset, rtol=1e-2)
    assert np.abs(response.rotation[far]).max() < 1e-2 * 0.9 * onset
    # then up to six times the onset: the first break within [0.9, 1] of it (at most
    # the weakest far-field beam's threshold), and a network of cracks cuts the skin
    # into pieces
    above = run_skin(lattice, criterion, LAW, restraint, eigenstrain, increments=[0.9, 5.1])
    breaks = above.kind == "break"
    first = 0.9 + above.load[breaks & (above.stage == "shrinkage_2")][0]
    assert below.stop_reason == above.stop_reason
    assert 0.9 <= first <= far_field_onset(criterion, np.flatnonzero(far)) / onset + 1e-9
    assert np.count_nonzero(~above.intact) > 0.05 * lattice.n_beams
    assert pieces(lattice, above.intact) >= 5
    assert above.energy_balance_error < 1e-9


def test_the_foundation_adds_its_stiffness_force_and_energy():
    lattice = skin_lattice(size=0.01)
    dofs = np.array([0, 1, 4])
    foundation = Foundation(dofs, [2.0, 3.0, 5.0])
    plain = SpringNetwork(lattice, LAW, lattice.n_dofs)
    founded = SpringNetwork(lattice, LAW, lattice.n_dofs, foundation=foundation)
    u = np.random.default_rng(0).normal(size=lattice.n_dofs) * 1e-6
    difference = (founded.assemble() - plain.assemble()).toarray()
    expected = np.zeros_like(difference)
    expected[dofs, dofs] = [2.0, 3.0, 5.0]
    np.testing.assert_array_equal(difference, expected)
    forces = founded.forces(u, 0.0)
    np.testing.assert_allclose(
        founded.internal_force(forces) - plain.internal_force(plain.forces(u, 0.0)),
        expected @ u,
        atol=1e-30,
    )
    assert founded.stored_energy(forces) - plain.stored_energy(plain.forces(u, 0.0)) == (
        pytest.approx(0.5 * u @ expected @ u, rel=1e-12)
    )
    assert plain.forces(u, 0.0).ground is None
    with pytest.raises(ValueError, match="at most once"):
        Foundation([1, 1], 1.0)


def test_a_free_edge_of_a_bonded_skin_relaxes_over_the_shear_lag_length():
    """Closed form of a straight free edge (x = 0) of a bonded skin under a uniform
    shrinkage: with ``u_y = 0`` along it, ``E / (1 - nu^2) h u'' = k u`` and no normal
    stress at the edge give ``u_x = -(1 + nu) eps_sh l_1 exp(-x / l_1)``, with
    ``l_1 = sqrt(E h / ((1 - nu^2) k))``: the edge moves in by ``(1 + nu) |eps_sh| l_1``."""
    properties = calibrate(E, NU)
    depth = 0.005
    lattice = build_lattice(
        Specimen(0.06, 0.06, depth),
        0.001,
        rng=np.random.default_rng(1),
        beam_modulus=properties.beam_modulus,
        inertia_factor=properties.inertia_factor,
    )
    k = shear_lag_stiffness(E, NU, depth)
    strain = -1e-4
    unbreakable = FailureCriterion(1.0, 1.0)
    result = run_skin(
        lattice, unbreakable, LAW, SkinRestraint(k), np.full(lattice.n_beams, strain)
    )
    u = result.displacement_field[: lattice.n_dofs].reshape(-1, 3)[:, 0]
    x, y = lattice.positions.T
    band = (y > 0.02) & (y < 0.04) & (x < 0.03)  # away from the other edges
    length = np.sqrt(E * depth / ((1 - NU**2) * k))
    amplitude = -(1 + NU) * strain * length
    (fit_amplitude, fit_length), _ = curve_fit(
        lambda s, a, b: a * np.exp(-s / b), x[band], u[band], p0=(amplitude, length)
    )
    assert fit_amplitude == pytest.approx(amplitude, rel=0.02)
    assert fit_length == pytest.approx(length, rel=0.05)
    closed_form = amplitude * np.exp(-x[band] / length)
    assert np.abs(u[band] - closed_form).max() < 0.05 * amplitude
