"""Unilateral contact with Coulomb friction between rigid bodies: cells and plates.

When a beam breaks, its facet becomes an interface between the two rigid polygonal
cells; its two end points are contact points. The supports and the loading plate of a
bending test touch the cells of a face the same way (:mod:`beamparticle.lattice.plates`).
At a point ``p`` between body i and body j, the relative displacement

    Delta(p) = u_j(p) - u_i(p),   u_b(p) = u_b + theta_b z x (p - x_b)

(:mod:`~beamparticle.lattice.kinematics`) gives the normal gap
``g_n = n . Delta - eta g_sh - g_0`` (positive when open; ``n`` the unit normal from i
to j; ``g_sh = eps_sh l`` the opening of free shrinkage of a facet, since the cells
shrink with the material; ``g_0`` an offset, the gap of a plate when it was placed)
and the tangential displacement ``g_t = t . Delta`` with ``t = z x n``.

Contact law at each point (penalty regularisation):

* open (``g_n >= 0``): no force;
* closed: normal force ``N = -k_n g_n >= 0`` (no tension), tangential force
  ``F_t = k_t (g_t - g_p)`` while ``|F_t| < mu N`` (stick), else ``F_t = s mu N``
  with the plastic slip ``g_p`` moving in the direction ``s`` (slip). The elastic part
  ``F_t^2 / (2 k_t)`` is stored energy; ``F_t dg_p`` is dissipated. A frictionless
  point (``mu = 0``) slides freely as soon as it closes (it never sticks).

Penalty stiffnesses of a facet come from the broken beam: ``k_n = kn_factor E_b A /
(2 l)`` and ``k_t = kt_factor 6 E_b I / l^3`` per point, so that with the default
factors 1 a closed, sticking facet has the axial and shear stiffness of the intact beam.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.sparse as sp

from beamparticle.lattice.kinematics import relative_motion_rows

__all__ = [
    "ContactLaw",
    "ContactPoints",
    "ContactBatch",
    "ContactSet",
    "OPEN",
    "STICK",
    "SLIP",
]

#: contact point states
OPEN, STICK, SLIP = 0, 1, 2


@dataclass(frozen=True)
class ContactLaw:
    """Coulomb friction coefficient and penalty stiffness factors (dimensionless)."""

    friction_coefficient: float = 0.3
    normal_stiffness_factor: float = 1.0
    tangential_stiffness_factor: float = 1.0


@dataclass(frozen=True)
class ContactBatch:
    """Contact points to create, each between two rigid bodies (arrays of k points).

    ``dofs`` (k, 6) the DOFs of body i then body j; ``normal`` and ``tangential``
    (k, 6) the coefficients of ``n . Delta`` and ``t . Delta`` on them;
    ``normal_stiffness``, ``tangential_stiffness`` (N/m); ``friction`` (Coulomb mu);
    ``shrinkage_opening`` (m per unit eigenstrain multiplier); ``ids`` unique labels
    (facet point ``2 k + a`` is end ``a`` of beam k; plates use labels beyond them);
    ``beam`` the broken beam of a facet point, -1 otherwise.
    """

    dofs: np.ndarray
    normal: np.ndarray
    tangential: np.ndarray
    normal_stiffness: np.ndarray
    tangential_stiffness: np.ndarray
    friction: np.ndarray
    shrinkage_opening: np.ndarray
    ids: np.ndarray
    beam: np.ndarray

    def __len__(self) -> int:
        return len(self.ids)

    def subset(self, mask: np.ndarray) -> ContactBatch:
        """Return the points where `mask` (a boolean or index array)."""
        return ContactBatch(
            **{name: getattr(self, name)[mask] for name in self.__dataclass_fields__}
        )


@dataclass(frozen=True)
class ContactPoints:
    """The two potential contact points of every beam's facet.

    Point ``2 k + a`` is end ``a`` of the facet of beam k: between cell i and cell j of
    the beam, normal to the facet. Arrays have one entry per point (2 m).
    """

    beam: np.ndarray
    dofs: np.ndarray
    normal: np.ndarray
    tangential: np.ndarray
    normal_stiffness: np.ndarray
    tangential_stiffness: np.ndarray
    shrinkage_opening_per_strain: np.ndarray
    friction_coefficient: float

    @classmethod
    def of_lattice(cls, lattice, law: ContactLaw) -> ContactPoints:
        beams = np.repeat(np.arange(lattice.n_beams), 2)
        points = lattice.facet_points.reshape(-1, 2)
        normal = lattice.beam_direction[beams]
        tangent = np.column_stack([-normal[:, 1], normal[:, 0]])
        i, j = lattice.beam_cells[beams, 0], lattice.beam_cells[beams, 1]
        dofs_i = 3 * i[:, None] + np.arange(3)
        dofs_j = 3 * j[:, None] + np.arange(3)
        at_i, at_j = lattice.positions[i], lattice.positions[j]
        dofs, normal_coefficients = relative_motion_rows(
            dofs_i, at_i, dofs_j, at_j, points, normal
        )
        _, tangential_coefficients = relative_motion_rows(
            dofs_i, at_i, dofs_j, at_j, points, tangent
        )
        length = lattice.beam_length[beams]
        return cls(
            beam=beams,
            dofs=dofs,
            normal=normal_coefficients,
            tangential=tangential_coefficients,
            normal_stiffness=law.normal_stiffness_factor
            * lattice.beam_modulus
            * lattice.beam_area[beams]
            / (2 * length),
            tangential_stiffness=law.tangential_stiffness_factor
            * 6
            * lattice.beam_modulus
            * lattice.beam_inertia[beams]
            / length**3,
            shrinkage_opening_per_strain=length,
            friction_coefficient=law.friction_coefficient,
        )

    def of_beams(self, beams: np.ndarray) -> np.ndarray:
        """Return the indices of the two points of each of `beams`."""
        beams = np.asarray(beams)
        return np.column_stack([2 * beams, 2 * beams + 1]).ravel()

    def shrinkage_opening(self, ids: np.ndarray, beam_eigenstrain: np.ndarray) -> np.ndarray:
        """The free opening (m) of the points `ids` under the beams' `beam_eigenstrain`
        ((m,), per unit multiplier): ``eps l`` of each point's beam."""
        return beam_eigenstrain[self.beam[ids]] * self.shrinkage_opening_per_strain[ids]

    def batch(self, ids: np.ndarray, beam_eigenstrain: np.ndarray) -> ContactBatch:
        """Return the points `ids` to create, with the shrinkage opening of `beam_eigenstrain`."""
        ids = np.asarray(ids, dtype=np.int64)
        beam = self.beam[ids]
        return ContactBatch(
            dofs=self.dofs[ids],
            normal=self.normal[ids],
            tangential=self.tangential[ids],
            normal_stiffness=self.normal_stiffness[ids],
            tangential_stiffness=self.tangential_stiffness[ids],
            friction=np.full(len(ids), self.friction_coefficient),
            shrinkage_opening=self.shrinkage_opening(ids, beam_eigenstrain),
            ids=ids,
            beam=beam,
        )


def _rows(dofs: np.ndarray, coefficients: np.ndarray, n_dofs: int) -> sp.csr_matrix:
    """CSR rows with six entries each, in the given order (explicit zeros kept)."""
    count = len(dofs)
    return sp.csr_matrix(
        (coefficients.ravel(), dofs.ravel(), 6 * np.arange(count + 1)), shape=(count, n_dofs)
    )


class ContactSet:
    """The contact points that exist, in creation order, and their states.

    Per point: ``ids`` (labels), ``beam`` (-1 for points that are not a facet's),
    ``status`` (OPEN, STICK, SLIP), ``plastic_slip`` (m), ``slip_sign``, stiffnesses,
    ``friction`` (Coulomb mu), the shrinkage opening per unit eigenstrain multiplier
    (``eigen``, m), the gap ``offset`` (m) and the operator rows to ``n . Delta`` and
    ``t . Delta``.
    """

    def __init__(self, n_dofs: int):
        self.n_dofs = n_dofs
        self.ids = np.zeros(0, dtype=np.int64)
        self.beam = np.zeros(0, dtype=np.int64)
        self.status = np.zeros(0, dtype=np.int8)
        self.plastic_slip = np.zeros(0)
        self.slip_sign = np.zeros(0)
        self.normal_stiffness = np.zeros(0)
        self.tangential_stiffness = np.zeros(0)
        self.friction = np.zeros(0)
        self.eigen = np.zeros(0)
        self.offset = np.zeros(0)
        self.dofs = np.zeros((0, 6), dtype=np.int64)
        self.normal_coefficients = np.zeros((0, 6))
        self.tangential_coefficients = np.zeros((0, 6))
        self._rows = None  # (normal, tangential) rows of the existing points, when built

    @cached_property
    def _empty(self) -> sp.csr_matrix:
        return sp.csr_matrix((0, self.n_dofs))

    @property
    def normal_rows(self) -> sp.csr_matrix:
        """(points, N) rows giving ``n . Delta`` of each existing point."""
        return self._operator_rows()[0]

    @property
    def tangential_rows(self) -> sp.csr_matrix:
        """(points, N) rows giving ``t . Delta`` of each existing point."""
        return self._operator_rows()[1]

    @property
    def normal_rows_t(self):
        """Transpose of `normal_rows` (a view: no copy)."""
        return self.normal_rows.T

    @property
    def tangential_rows_t(self):
        """Transpose of `tangential_rows` (a view: no copy)."""
        return self.tangential_rows.T

    def measures(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(n . Delta, t . Delta)`` (m) of every existing point for displacements `u`.

        Each point's rows touch the six DOFs of its two bodies: gathered, not multiplied
        by the sparse rows (the cheap form for the few hundred points of a crack).
        """
        values = u[self.dofs]
        return (
            np.einsum("ij,ij->i", self.normal_coefficients, values),
            np.einsum("ij,ij->i", self.tangential_coefficients, values),
        )

    def _operator_rows(self):
        if self._rows is None:  # rebuilt once after points are added or removed
            self._rows = (
                _rows(self.dofs, self.normal_coefficients, self.n_dofs),
                _rows(self.dofs, self.tangential_coefficients, self.n_dofs),
            )
        return self._rows

    def __len__(self) -> int:
        return len(self.ids)

    def add(
        self, batch: ContactBatch, *, status: int = OPEN, offset=None, plastic_slip=None
    ) -> np.ndarray:
        """Create the points of `batch` in `status`, with gap `offset` and `plastic_slip`
        (m, default 0); return their positions."""
        k = len(batch)
        start = len(self.ids)
        self.ids = np.concatenate([self.ids, batch.ids])
        self.beam = np.concatenate([self.beam, batch.beam])
        self.status = np.concatenate([self.status, np.full(k, status, dtype=np.int8)])
        self.plastic_slip = np.concatenate(
            [self.plastic_slip, np.zeros(k) if plastic_slip is None else plastic_slip]
        )
        self.slip_sign = np.concatenate([self.slip_sign, np.zeros(k)])
        self.normal_stiffness = np.concatenate([self.normal_stiffness, batch.normal_stiffness])
        self.tangential_stiffness = np.concatenate(
            [self.tangential_stiffness, batch.tangential_stiffness]
        )
        self.friction = np.concatenate([self.friction, batch.friction])
        self.eigen = np.concatenate([self.eigen, batch.shrinkage_opening])
        self.offset = np.concatenate([self.offset, np.zeros(k) if offset is None else offset])
        self.dofs = np.concatenate([self.dofs, batch.dofs])
        self.normal_coefficients = np.concatenate([self.normal_coefficients, batch.normal])
        self.tangential_coefficients = np.concatenate(
            [self.tangential_coefficients, batch.tangential]
        )
        self._rows = None
        return np.arange(start, start + k)

    def remove(self, positions: np.ndarray) -> None:
        """Delete the points at `positions` (material cut away, a fragment released)."""
        keep = np.ones(len(self.ids), dtype=bool)
        keep[np.asarray(positions, dtype=np.int64)] = False
        for name in (
            "ids",
            "beam",
            "status",
            "plastic_slip",
            "slip_sign",
            "normal_stiffness",
            "tangential_stiffness",
            "friction",
            "eigen",
            "offset",
            "dofs",
            "normal_coefficients",
            "tangential_coefficients",
        ):
            setattr(self, name, getattr(self, name)[keep])
        self._rows = None

    def touching(self, dofs: np.ndarray) -> np.ndarray:
        """Return the positions of the points whose bodies own any of `dofs`."""
        return np.flatnonzero(np.isin(self.dofs, dofs).any(axis=1))
