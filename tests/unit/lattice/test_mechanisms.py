"""Mechanisms of cracked lattices, on states built by hand."""

import numpy as np
import pytest

from beamparticle.lattice.contact import OPEN, SLIP, STICK, ContactLaw
from beamparticle.lattice.mechanisms import find_mechanisms, intact_bodies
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
