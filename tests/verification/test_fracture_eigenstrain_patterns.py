"""Stages whose eigenstrain is not proportional in space (``Stage.eigenstrain``): the
eigenstrain reached is kept and the new pattern adds to it, as a drying whose profile
changes needs (:meth:`beamparticle.lattice.springs.SpringNetwork.rebase_eigenstrain`)."""

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve

from beamparticle.coupling.shrinkage import beam_eigenstrain
from beamparticle.lattice.assembly import beam_response
from beamparticle.lattice.contact import ContactLaw
from beamparticle.lattice.cracks import facet_openings
from beamparticle.lattice.failure import FailureCriterion
from beamparticle.lattice.fracture import FractureSolver, Stage
from beamparticle.lattice.skin import shear_lag_stiffness, skin_foundation
from beamparticle.lattice.springs import SpringNetwork
from tests.fracture_helpers import skin_lattice

E, NU, DEPTH = 34e9, 0.2, 0.002
LAW = ContactLaw(0.3)
ONSET = 1.2e-4  # critical strain of the criterion (before its scatter)


def skin(seed=1, size=0.03):
    return skin_lattice(size, seed, DEPTH, E, NU)


def edge_pattern(lattice, strain):
    """A shrinkage twice as strong at the left edge as in the bulk, decaying over 5 mm."""
    x = lattice.positions[:, 0] - lattice.specimen.bounds[0]
    return beam_eigenstrain(lattice, strain * (1.0 + np.exp(-x / 0.005)))


def solver_for(lattice, criterion, pattern):
    return FractureSolver(
        lattice,
        criterion,
        LAW,
        beam_eigenstrain=pattern,
        foundation=skin_foundation(lattice, shear_lag_stiffness(E, NU, DEPTH)),
    )


def shrink(name, eigenstrain=None, end=1.0):
    return Stage(name, prescribed=np.zeros(0, dtype=np.int64), eigen_rate=1.0, end=end,
                 eigenstrain=eigenstrain)  # fmt: skip


def test_a_new_pattern_adds_to_the_eigenstrain_reached_elastic():
    """Uniform A, then the pattern B - A: the elastic state of B, solved independently."""
    lattice = skin()
    strong = FailureCriterion(1.0, 1.0)  # nothing breaks
    uniform = np.full(lattice.n_beams, -1e-4)
    target = edge_pattern(lattice, -1e-4)
    solver = solver_for(lattice, strong, uniform)
    result = solver.run([shrink("uniform"), shrink("edge", target - uniform, end=1.0)])
    assert result.intact.all()
    # independently: K u = f(B) with the same springs, one linear solve
    network = SpringNetwork(
        lattice, LAW, lattice.n_dofs, target,
        foundation=skin_foundation(lattice, shear_lag_stiffness(E, NU, DEPTH)),
    )  # fmt: skip
    load = -network.internal_force(network.forces(np.zeros(lattice.n_dofs), 1.0))
    expected = spsolve(sp.csc_matrix(network.assemble()), load)
    u = result.displacement_field[: lattice.n_dofs]
    assert np.abs(expected).max() > 1e-7  # the edge moves: a real field
    assert np.allclose(u, expected, rtol=0, atol=1e-9 * np.abs(expected).max())
    # the failure index at the end is that of the mechanical strain of B
    response = beam_response(lattice, u, beam_eigenstrain=target)
    index = strong.index(response.mechanical_strain, response.rotation)
    end = result.stage_ends["edge"]
    assert np.allclose(end.failure_index, index, rtol=1e-8, atol=1e-14)
    assert result.energy_balance_error < 1e-10


def test_a_rebased_pattern_equal_to_the_old_one_changes_nothing():
    """Proportional loading cut in two, with and without the rebase: the same breaks."""
    lattice = skin()
    criterion = FailureCriterion(ONSET, 2e-3).with_scatter(
        lattice.n_beams, 8.0, rng=np.random.default_rng(2)
    )
    pattern = np.full(lattice.n_beams, -2.0 * ONSET)
    plain = solver_for(lattice, criterion, pattern).run(
        [shrink("first", end=0.75), shrink("second", end=0.75)]
    )
    rebased = solver_for(lattice, criterion, pattern).run(
        [shrink("first", end=0.75), shrink("second", pattern, end=0.75)]
    )
    first_breaks = np.count_nonzero(plain.broken_stage == "first")
    assert first_breaks >= 3 and len(plain.broken_order) > first_breaks + 3  # both crack
    assert np.array_equal(plain.broken_order, rebased.broken_order)
    assert np.array_equal(plain.broken_stage, rebased.broken_stage)
    scale = np.abs(plain.displacement_field).max()
    assert np.allclose(rebased.displacement_field, plain.displacement_field, atol=1e-9 * scale)
    breaks = plain.kind == "break"
    assert np.allclose(rebased.load[breaks], plain.load[breaks], rtol=1e-9)
    assert rebased.energy_balance_error < 1e-10 and plain.energy_balance_error < 1e-10


def test_cracks_under_a_changing_profile_open_by_the_whole_eigenstrain():
    """Uniform shrinkage, then a profile that grows at one edge, with breaks in both: the
    gaps of open facets are those of the total eigenstrain, the energy balances."""
    lattice = skin()
    criterion = FailureCriterion(ONSET, 2e-3).with_scatter(
        lattice.n_beams, 8.0, rng=np.random.default_rng(3)
    )
    uniform = np.full(lattice.n_beams, -1.1 * ONSET)
    target = edge_pattern(lattice, -1.6 * ONSET)
    result = solver_for(lattice, criterion, uniform).run(
        [shrink("uniform"), shrink("edge", target - uniform)]
    )
    in_uniform = np.count_nonzero(result.broken_stage == "uniform")
    assert in_uniform >= 2 and len(result.broken_order) - in_uniform >= 5
    # the beams that broke under the edge profile lie nearer the drying edge
    edge_breaks = result.broken_order[result.broken_stage == "edge"]
    assert (
        np.median(lattice.positions[lattice.beam_cells[edge_breaks]].mean(axis=1)[:, 0])
        < 0.5 * 0.03
    )
    end = result.stage_ends["edge"]
    u = end.u[: lattice.n_dofs]
    total = facet_openings(lattice, u, target).ravel()
    open_points = np.isfinite(end.facet_gap) & (end.facet_status == 0)
    assert open_points.sum() >= 4
    assert np.allclose(end.facet_gap[open_points], total[open_points], rtol=1e-9, atol=1e-15)
    # the intact beams' failure index: that of the total eigenstrain, none above 1
    response = beam_response(lattice, u, beam_eigenstrain=target, intact=end.intact)
    index = criterion.index(response.mechanical_strain, response.rotation)
    assert np.allclose(end.failure_index[end.intact], index[end.intact], rtol=1e-8, atol=1e-12)
    assert end.failure_index.max() <= 1.0 + 1e-9
    assert result.energy_balance_error < 1e-9


def test_the_rebase_keeps_every_force():
    lattice = skin(size=0.01)
    network = SpringNetwork(lattice, LAW, lattice.n_dofs, -1e-4)
    network.remove_beams([0, 5], contact=True)
    u = np.random.default_rng(0).normal(scale=1e-7, size=lattice.n_dofs)
    before = network.forces(u, 0.7)
    network.rebase_eigenstrain(0.7, edge_pattern(lattice, -1e-4))
    after = network.forces(u, 0.0)
    for name in ("beam", "gap", "normal"):
        assert np.allclose(getattr(after, name), getattr(before, name), rtol=1e-12, atol=1e-20)
    # a facet opened later carries the fixed part of its free opening
    network.remove_beams([9], contact=True)
    gap = network.forces(u, 0.5).gap[-2:]
    expected = facet_openings(lattice, u, -0.7e-4 + 0.5 * edge_pattern(lattice, -1e-4))[9]
    assert gap == pytest.approx(expected, rel=1e-12)
