"""Rigid loading and support plates in unilateral contact with the cells of a face.

A plate spans a few cells of the bottom or top face and moves as a rigid body with
three DOFs ``(ux, uy, theta)`` about the middle of its face, ``x_p`` on the face. Each
cell it covers touches it at one point, the face point below (or above) its seed, with
the contact law of broken facets (:mod:`beamparticle.lattice.contact`): the plate
pushes and never pulls, the cell may lift off. A plate may have Coulomb friction or
none. The plate spreads its load over several cells, so the specimen is not crushed
under a single loaded cell; the test that uses it chooses which of its DOFs to hold
(:mod:`beamparticle.lattice.bending`). Its normal stiffness per point is
:data:`STIFFNESS_FACTOR` times the median axial beam stiffness, far above the cells'
own (a rigid plate), and so is its tangential stiffness while it sticks.

A hinged plate turns freely about its centre. Free, its rotation would be a mechanism
whenever it touches the beam at one point only, or at points on one side of the hinge
(a plate about to tip onto its next point), a state the event-driven solver passes
through; :func:`hinge_stiffness` gives the hinge a rotational spring
:data:`HINGE_FACTOR` times the rotational stiffness of the plate bedded on all its
points, which keeps the system regular and carries a negligible moment (the plate
turns until it bears on the points that hold it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from beamparticle.errors import InputError
from beamparticle.lattice.contact import ContactBatch
from beamparticle.lattice.kinematics import relative_motion_rows

__all__ = [
    "RigidPlate",
    "place_plate",
    "plate_contacts",
    "contact_stiffness",
    "hinge_stiffness",
    "HINGE_FACTOR",
]

#: plate contact stiffness / median axial beam stiffness
STIFFNESS_FACTOR = 1e3
#: hinge stiffness / rotational stiffness of the plate bedded on all its points
HINGE_FACTOR = 1e-7


@dataclass(frozen=True)
class RigidPlate:
    """A plate of `width` (m) centred at `centre` (x, m) on `face`, touching `cells`.

    `friction` is the Coulomb coefficient of its contacts with the cells (0: none).
    """

    name: str
    face: str
    centre: float
    width: float
    cells: np.ndarray
    friction: float = 0.0


def contact_stiffness(lattice) -> float:
    """Normal (and sticking tangential) stiffness of each plate contact point (N/m)."""
    return STIFFNESS_FACTOR * float(np.median(lattice.mode_stiffness[:, 0]))


def hinge_stiffness(lattice, plate: RigidPlate) -> float:
    """Rotational stiffness of the hinge of `plate` (N m/rad): :data:`HINGE_FACTOR`
    times ``k sum_i (x_i - centre)^2``, the plate's rotational stiffness when every
    point it covers bears on it (``k``: :func:`contact_stiffness`)."""
    arm = lattice.positions[plate.cells, 0] - plate.centre
    return HINGE_FACTOR * contact_stiffness(lattice) * float(np.sum(arm**2))


def place_plate(
    lattice, name: str, face: str, centre: float, width: float, *, friction: float = 0.0
) -> RigidPlate:
    """Return the plate covering the cells of `face` whose seeds lie within the width."""
    face_cells = lattice.face_cells(face)
    x = lattice.positions[face_cells, 0]
    covered = face_cells[np.abs(x - centre) <= width / 2]
    if covered.size < 2:
        raise InputError(
            f"the {name} plate ({width:g} m wide at x = {centre:g} m) covers fewer than two "
            "cells: make it wider than two cell sizes",
            key="bending.plate_width",
        )
    return RigidPlate(name, face, float(centre), float(width), covered, float(friction))


def plate_contacts(
    lattice, plates: list[RigidPlate], first_plate_dof: int, *, first_id: int
) -> ContactBatch:
    """Return the contact points of the plates with the cells they cover.

    Plate p owns DOFs ``first_plate_dof + 3 p + (0, 1, 2)``; the points are labelled
    from `first_id` on. Body i of each point is the cell, body j the plate; the normal
    points from the cell to the plate (down for a support, up for a loading plate).
    """
    xmin, ymin, xmax, ymax = lattice.specimen.bounds
    parts = []
    for p, plate in enumerate(plates):
        cells = plate.cells
        k = len(cells)
        below = plate.face == "bottom"
        face_y = ymin if below else ymax
        points = np.column_stack([lattice.positions[cells, 0], np.full(k, face_y)])
        normal = np.tile([0.0, -1.0 if below else 1.0], (k, 1))
        tangent = np.column_stack([-normal[:, 1], normal[:, 0]])
        cell_dofs = 3 * cells[:, None] + np.arange(3)
        plate_dofs = np.tile(first_plate_dof + 3 * p + np.arange(3), (k, 1))
        centre = np.tile([plate.centre, face_y], (k, 1))
        at_cell = lattice.positions[cells]
        dofs, normal_rows = relative_motion_rows(
            cell_dofs, at_cell, plate_dofs, centre, points, normal
        )
        _, tangential_rows = relative_motion_rows(
            cell_dofs, at_cell, plate_dofs, centre, points, tangent
        )
        parts.append((dofs, normal_rows, tangential_rows, np.full(k, plate.friction)))
    stiffness = contact_stiffness(lattice)
    dofs, normal, tangential, friction = (
        np.concatenate(column) for column in zip(*parts, strict=True)
    )
    count = len(dofs)
    return ContactBatch(
        dofs=dofs,
        normal=normal,
        tangential=tangential,
        normal_stiffness=np.full(count, stiffness),
        tangential_stiffness=np.full(count, stiffness),
        friction=friction,
        shrinkage_opening=np.zeros(count),
        ids=first_id + np.arange(count),
        beam=np.full(count, -1),
    )
