"""Mechanisms of cracked lattices, on states built by hand."""

import numpy as np
import pytest

from beamparticle.lattice.backends import SingularMatrixError
from beamparticle.lattice.contact import OPEN, SLIP, STICK, ContactLaw
from beamparticle.lattice.free_parts import NEAR_MECHANISM_TOLERANCES, FreeParts
from beamparticle.lattice.mechanisms import (
    NoLoadPathError,
    RunawayMotionError,
    find_mechanisms,
    intact_bodies,
    runaway_motion,
)
from beamparticle.lattice.model import dof
from beamparticle.lattice.springs import SpringNetwork
from tests.fracture_helpers import small_lattice


@pytest.fixture(scope="module")
def lattice():
    return small_lattice(length=0.02, height=0.01, cell_size=0.001, seed=1)


def isolated(lattice, cell, statuses):
    """A network where every beam of `cell` is broken; its contact points get `statuses`
    (by position, the rest open); the specimen is held at its left face."""
    network = SpringNetwork(lattice, ContactLaw(0.3), lattice.n_dofs)
    beams = np.flatnonzero((lattice.beam_cells == cell).any(axis=1))
    network.remove_beams(beams, contact=True)
    status = np.full(len(network.contacts), OPEN, dtype=np.int8)
    status[: len(statuses)] = statuses
    network.contacts.status[:] = status
    left = lattice.face_cells("left")
    held = np.r_[dof(left, "ux"), dof(left, "uy"), dof(left, "theta")]
    return network, held


def middle_cell(lattice):
    centre = np.array([0.01, 0.005])
    return int(np.argmin(np.linalg.norm(lattice.positions - centre, axis=1)))


def test_the_intact_lattice_held_at_a_face_has_no_mechanism(lattice):
    network = SpringNetwork(lattice, ContactLaw(0.3), lattice.n_dofs)
    left = lattice.face_cells("left")
    held = np.r_[dof(left, "ux"), dof(left, "uy")]
    assert find_mechanisms(network, held) == []
    assert intact_bodies(network)[0] == 1


@pytest.mark.parametrize(
    "statuses, freedoms",
    [
        ([], 3),  # every contact open: a loose cell
        ([SLIP], 2),  # one sliding point holds it along its normal only
        ([STICK], 1),  # one sticking point: it can still turn about the point
    ],
)
def test_a_cell_held_by_fewer_than_three_directions_is_a_mechanism(lattice, statuses, freedoms):
    cell = middle_cell(lattice)
    network, held = isolated(lattice, cell, statuses)
    mechanisms = find_mechanisms(network, held)
    assert len(mechanisms) == 1
    (mechanism,) = mechanisms
    assert list(mechanism.cells) == [cell]
    assert mechanism.freedoms == freedoms
    assert mechanism.links == 2 * len(statuses) - statuses.count(SLIP)
    assert "1 cells in 1 piece(s)" in mechanism.describe(lattice)


def test_two_sticking_points_hold_a_cell(lattice):
    cell = middle_cell(lattice)
    network, held = isolated(lattice, cell, [STICK, STICK])
    # the two points of one facet: normal and tangential at two places, rank 3
    assert find_mechanisms(network, held) == []


def test_an_unheld_specimen_can_move_rigidly(lattice):
    network = SpringNetwork(lattice, ContactLaw(0.3), lattice.n_dofs)
    (mechanism,) = find_mechanisms(network, np.zeros(0, dtype=np.int64))
    assert mechanism.cells.size == lattice.n_cells and mechanism.freedoms == 3


def test_an_extra_body_with_no_contact_is_free(lattice):
    network = SpringNetwork(lattice, ContactLaw(0.3), lattice.n_dofs + 3)
    left = lattice.face_cells("left")
    held = np.r_[dof(left, "ux"), dof(left, "uy"), lattice.n_dofs, lattice.n_dofs + 1]
    (mechanism,) = find_mechanisms(network, held)
    assert mechanism.cells.size == 0 and list(mechanism.extra_bodies) == [0]
    assert mechanism.freedoms == 1  # its rotation
    assert "the plate" in mechanism.describe(lattice, ("plate",))


def test_a_cell_tied_to_the_ground_is_no_mechanism(lattice):
    """A loose cell on a foundation (the substrate of a skin) is held by its springs."""
    from beamparticle.lattice.springs import Foundation

    cell = middle_cell(lattice)
    network, held = isolated(lattice, cell, [])
    assert len(find_mechanisms(network, held)) == 1
    network.foundation = Foundation(np.array([dof(cell, "ux"), dof(cell, "uy")]), 1e6)
    (mechanism,) = find_mechanisms(network, held)  # it can still turn about its seed
    assert mechanism.freedoms == 1
    network.foundation = Foundation(np.arange(3 * cell, 3 * cell + 3), 1e6)
    assert find_mechanisms(network, held) == []


def cut(lattice, x_cut):
    """A network cut by a vertical crack at `x_cut` (m), every point on it sticking,
    held at its left face; and the cells right of the crack."""
    network = SpringNetwork(lattice, ContactLaw(0.3), lattice.n_dofs)
    x = lattice.positions[lattice.beam_cells, 0]
    network.remove_beams(
        np.flatnonzero((x.min(axis=1) < x_cut) & (x.max(axis=1) >= x_cut)), contact=True
    )
    network.contacts.status[:] = STICK
    assert intact_bodies(network)[0] == 2
    left = lattice.face_cells("left")
    held = np.r_[dof(left, "ux"), dof(left, "uy"), dof(left, "theta")]
    return network, held, np.flatnonzero(lattice.positions[:, 0] >= x_cut)


def test_a_state_moving_a_piece_beyond_the_bound_is_a_runaway_motion_of_the_piece(lattice):
    network, _, right = cut(lattice, 0.01)
    u = np.zeros(lattice.n_dofs)
    u[dof(right, "uy")] = 0.009
    assert runaway_motion(network, u, 0.01) is None
    # one cell of the piece beyond the bound: the piece moves, whole
    u[dof(right[:1], "uy")] = 0.02
    error = runaway_motion(network, u, 0.01)
    assert isinstance(error, RunawayMotionError)
    assert "moved a cell by 0.02 m, more than 0.01 m" in str(error)
    mechanism = error.mechanism
    np.testing.assert_array_equal(mechanism.cells, right)
    assert mechanism.pieces == 1 and mechanism.freedoms == 1
    assert mechanism.extra_bodies.size == 0
    # every point of the crack touches the piece and holds it; open points do not
    assert mechanism.links == len(network.contacts) > 0
    network.contacts.status[: len(network.contacts) // 2] = OPEN
    assert runaway_motion(network, u, 0.01).mechanism.links == len(network.contacts) // 2
    # both pieces beyond the bound: every cell, in two pieces
    u[dof(np.setdiff1d(np.arange(lattice.n_cells), right), "ux")] = -0.03
    mechanism = runaway_motion(network, u, 0.01).mechanism
    assert mechanism.cells.size == lattice.n_cells and mechanism.pieces == 2


def release(network, error, held, limit):
    parts = FreeParts(network.lattice, (), max_fragment_fraction=limit)
    removed = []
    dofs = parts.release(network, error, held, 0.5, load_body=None, remove_contacts=removed.append)
    return parts, dofs, removed


def test_a_runaway_piece_no_pivot_flags_is_released_when_small_and_stops_the_run_if_not(
    lattice,
):
    # a small piece at the right end, held by its sticking crack: no mechanism, even
    # nearly; a state that moves it by 5 cm is taken for its free motion and releases it
    network, held, right = cut(lattice, 0.019)
    for tolerance in (1e-9, *NEAR_MECHANISM_TOLERANCES):
        assert find_mechanisms(network, held, rank_tolerance=tolerance) == []
    u = np.zeros(lattice.n_dofs)
    u[dof(right, "uy")] = 0.05
    error = runaway_motion(network, u, 0.01)
    parts, dofs, removed = release(network, error, held, 0.2)
    assert parts.cells == list(right) and parts.fragments == 1
    np.testing.assert_array_equal(
        dofs, np.sort(np.r_[dof(right, "ux"), dof(right, "uy"), dof(right, "theta")])
    )
    (positions,) = removed
    assert positions.size == len(network.contacts)  # every point of the crack goes
    # half the specimen: too large to release, the run stops with what moved
    network, held, right = cut(lattice, 0.01)
    u = np.zeros(lattice.n_dofs)
    u[dof(right, "uy")] = 0.05
    error = runaway_motion(network, u, 0.01)
    with pytest.raises(NoLoadPathError, match=r"nearly \(a state moved it further"):
        release(network, error, held, 0.2)
    # without a runaway state, an unexplained singularity still says so
    with pytest.raises(SingularMatrixError, match="ill-conditioned"):
        release(network, SingularMatrixError("singular"), held, 0.2)
