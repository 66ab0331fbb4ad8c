"""Free parts met during a fracture run: loose fragments released, plates held, the rest
reported.

A singular stiffness means something can move freely; :mod:`~beamparticle.lattice.
mechanisms` finds what. :class:`FreeParts` decides what the run does with it and keeps
what it did:

* a small loose fragment (cells cut off by cracks, at most ``max_fragment_fraction`` of
  the cells in all) is *released*: its DOFs are held where they are and its contact
  points removed, so that it supports nothing and the run goes on;
* a free plate (an extra rigid body touching nothing) is held where it is;
* a larger part raises :class:`~beamparticle.lattice.backends.SingularMatrixError`
  naming it, or :class:`~beamparticle.lattice.mechanisms.NoLoadPathError` when what
  moves leaves nothing to carry the loading plate (the specimen broke through, or the
  part under the plate broke free), which stops the run.

When no part moves at the exact rank test, looser tests find what can *nearly* move (an
ill-conditioned state: two halves of a broken beam touching at a few points).
"""

from __future__ import annotations

import logging
from collections.abc import Callable

import numpy as np

from beamparticle.lattice.backends import SingularMatrixError
from beamparticle.lattice.load_path import plate_footprint
from beamparticle.lattice.mechanisms import (
    Mechanism,
    NoLoadPathError,
    RunawayMotionError,
    find_mechanisms,
)
from beamparticle.lattice.model import cell_dofs, extra_dofs

__all__ = ["FreeParts", "NEAR_MECHANISM_TOLERANCES"]

logger = logging.getLogger(__name__)

#: when the factorisation finds the stiffness numerically singular and no part can move
#: freely, the rank tolerances tried to find what can *nearly* move (the pivot test of
#: the backends flags pivots below 1e-13 of the largest, i.e. directions held to about
#: sqrt(1e-13) ~ 3e-7 of the strongest constraint's length scale)
NEAR_MECHANISM_TOLERANCES = (1e-7, 1e-6, 1e-5, 1e-4)


class FreeParts:
    """The loose fragments a run released and the extra bodies it held.

    Parameters
    ----------
    lattice : Lattice
        The lattice of the run.
    extra_bodies : tuple of str
        Names of the extra rigid bodies (plates), in the order of their DOFs.
    max_fragment_fraction : float
        Fraction of the cells that loose fragments may make up in all.

    Attributes
    ----------
    cells : list of int
        The released cells, in the order of their release.
    fragments : int
        The number of fragments released.
    held : list of int
        The extra bodies held, in the order they were held.
    """

    def __init__(self, lattice, extra_bodies: tuple[str, ...], max_fragment_fraction: float):
        self.lattice = lattice
        self.extra_bodies = tuple(extra_bodies)
        self.max_fragment_fraction = max_fragment_fraction
        self.cells: list[int] = []
        self.fragments = 0
        self.held: list[int] = []

    @property
    def held_names(self) -> tuple[str, ...]:
        """The names of the extra bodies held."""
        return tuple(self.extra_bodies[body] for body in self.held)

    def held_dofs(self) -> np.ndarray:
        """The DOFs held for what was released: the released cells' and held bodies'."""
        return np.r_[cell_dofs(self.cells), extra_dofs(self.lattice, self.held)]

    def release(
        self,
        network,
        error: Exception,
        prescribed: np.ndarray,
        lam: float,
        *,
        load_body: int | None,
        remove_contacts: Callable[[np.ndarray], None],
    ) -> np.ndarray:
        """Release the small parts of `network` that can move freely; return their DOFs.

        `error` is the singular factorisation that led here, `prescribed` the DOFs held
        by the stage, `lam` its load parameter, `load_body` the extra body that loads
        the specimen (None: none); `remove_contacts(positions)` deletes contact points.
        Returns the DOFs to hold, not already prescribed. Raises
        :class:`SingularMatrixError` naming the part when it is too large (or when
        nothing can move: an ill-conditioned state).
        """
        lattice = self.lattice
        mechanisms = find_mechanisms(network, prescribed)
        nearly = ""
        for tolerance in NEAR_MECHANISM_TOLERANCES:
            if mechanisms:
                break
            # an ill-conditioned state: what can *nearly* move freely
            mechanisms = find_mechanisms(network, prescribed, rank_tolerance=tolerance)
            nearly = f", nearly (it is held to {tolerance:g} of its stiffness)"
        if not mechanisms and isinstance(error, RunawayMotionError):
            # a runaway state: its motion says what moved
            mechanisms = [error.mechanism]
            nearly = ", nearly (a state moved it further than the lattice's smallest side)"
        if not mechanisms:
            raise SingularMatrixError(
                f"{error}, yet no part of the lattice, its contacts and supports can "
                "move freely, even nearly (an ill-conditioned state)"
            ) from None
        limit = self.max_fragment_fraction * lattice.n_cells
        released = len(self.cells)
        for mechanism in mechanisms:
            released += mechanism.cells.size
            if released > limit:
                where = mechanism.describe(lattice, self.extra_bodies)
                what, error_type = self._what_moves(network, mechanism, load_body)
                message = f"at load {lam:.6g} {where}{nearly}: {what}, it can move freely"
                raise error_type(message) from None
        dofs = []
        for mechanism in mechanisms:
            logger.info(
                "releasing %s at load %g", mechanism.describe(lattice, self.extra_bodies), lam
            )
            if mechanism.cells.size:
                self.fragments += 1
                self.cells.extend(int(k) for k in mechanism.cells)
                cell_part = cell_dofs(mechanism.cells)
                remove_contacts(network.contacts.touching(cell_part))
                dofs.append(cell_part)
            for body in mechanism.extra_bodies:
                self.held.append(int(body))
                dofs.append(extra_dofs(lattice, [body]))
        return np.setdiff1d(np.concatenate(dofs), prescribed)

    def _what_moves(
        self, network, mechanism: Mechanism, load_body: int | None
    ) -> tuple[str, type[SingularMatrixError]]:
        """What a part too large to release says of the specimen, and the error to raise:
        :class:`NoLoadPathError` when no load path is left."""
        share = mechanism.cells.size / self.lattice.n_cells
        if share > 0.5 and mechanism.pieces > 1:
            return f"the specimen broke through into {mechanism.pieces} pieces", NoLoadPathError
        if share > 0.5:
            return "the specimen can move as a whole or about a hinge left of it", NoLoadPathError
        if self._carries_load(network, mechanism, load_body):
            return "the part under the loading plate broke free", NoLoadPathError
        if share > 0.25:  # a free piece that large is cut off by a crack through the specimen
            return "the specimen broke through: a part of it broke free", NoLoadPathError
        return "a part of the specimen broke free", SingularMatrixError

    def _carries_load(self, network, mechanism: Mechanism, load_body: int | None) -> bool:
        """Whether `mechanism` moves the loading body or cells under it."""
        if load_body is None:
            return False
        if load_body in mechanism.extra_bodies:
            return True
        points, _ = plate_footprint(network, extra_dofs(self.lattice, [load_body]))
        under = network.contacts.dofs[points]
        return bool(np.isin(cell_dofs(mechanism.cells), under).any())
