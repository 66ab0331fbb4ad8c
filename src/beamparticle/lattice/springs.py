"""The springs of the lattice in its current state: beams and contact points.

Every interaction is a linear spring on a row of a sparse operator (the DOFs to a
deformation): the three modes of each intact beam, the normal spring of each closed
contact point (broken facets, and the plates of a test) and the tangential spring of
each sticking one. A spring's force is ``k (row . u - eta * eigen - offset)``, with
``eta`` the eigenstrain multiplier of the load (shrinkage) and ``offset`` a reference
(plastic slip, the gap of a plate when it was placed, or what creep relaxed). Slipping
points carry the Coulomb force ``s mu N``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from beamparticle.lattice.assembly import spring_stiffness
from beamparticle.lattice.beam import ROTATION_PER_ANTISYMMETRIC_MODE
from beamparticle.lattice.contact import (
    OPEN,
    SLIP,
    STICK,
    ContactBatch,
    ContactLaw,
    ContactPoints,
    ContactSet,
)

__all__ = ["SpringNetwork", "SpringForces", "Foundation"]


@dataclass(frozen=True)
class Foundation:
    """Springs from DOFs to the fixed ground: ``dofs`` (k,) distinct DOF indices and
    their ``stiffness`` (k,) (N/m for a translation, N m/rad for a rotation); the force
    on DOF ``i`` is ``-stiffness_i (u_i - reference_i)``. The ``reference`` (k,) (zero
    unless given) is the rest position of each spring: the solver may move it (the
    hinge of a plate that lets go of the specimen keeps its turn,
    :meth:`~beamparticle.lattice.stage_system.StageSystem.move_ground_reference`)."""

    dofs: np.ndarray
    stiffness: np.ndarray
    reference: np.ndarray | None = None

    def __post_init__(self) -> None:
        dofs = np.asarray(self.dofs, dtype=np.int64)
        stiffness = np.broadcast_to(np.asarray(self.stiffness, dtype=float), dofs.shape).copy()
        if len(np.unique(dofs)) != len(dofs):
            raise ValueError("a foundation ties each DOF at most once")
        if not np.all(stiffness > 0):
            raise ValueError("foundation stiffnesses must be positive")
        reference = np.zeros(dofs.shape) if self.reference is None else self.reference
        reference = np.broadcast_to(np.asarray(reference, dtype=float), dofs.shape).copy()
        object.__setattr__(self, "dofs", dofs)
        object.__setattr__(self, "stiffness", stiffness)
        object.__setattr__(self, "reference", reference)

    def matrix(self, n_dofs: int) -> sp.csc_matrix:
        """Return the (N, N) diagonal stiffness of the springs."""
        diagonal = np.zeros(n_dofs)
        diagonal[self.dofs] = self.stiffness
        return sp.csc_matrix(sp.diags(diagonal))


@dataclass(frozen=True, slots=True)
class SpringForces:
    """The forces of every spring for one displacement field (or its rate per unit load).

    Attributes
    ----------
    beam : ndarray
        (3 m,) mode forces of the beams: axial force (N) and the two modal moments (N m);
        zero for broken beams.
    normal, tangential : ndarray
        Per existing contact point: the normal spring force (N, negative in compression)
        and the tangential force (N).
    gap, slide : ndarray
        Per existing contact point: the normal gap (m, positive open, the free shrinkage
        opening subtracted) and the tangential displacement (m).
    ground : ndarray or None
        (k,) forces of the foundation springs (N, ``k u`` at each tied DOF), None
        without a foundation.
    """

    beam: np.ndarray
    normal: np.ndarray
    tangential: np.ndarray
    gap: np.ndarray
    slide: np.ndarray
    ground: np.ndarray | None = None

    def plus(self, rate: SpringForces, lam: float) -> SpringForces:
        """Return ``self + lam * rate`` (the forces at load `lam` of an affine state)."""
        return SpringForces(
            self.beam + lam * rate.beam,
            self.normal + lam * rate.normal,
            self.tangential + lam * rate.tangential,
            self.gap + lam * rate.gap,
            self.slide + lam * rate.slide,
            None if self.ground is None else self.ground + lam * rate.ground,
        )

    def zeros(self) -> SpringForces:
        """Return zero forces of the same shapes (read-only views: no memory)."""
        return SpringForces(
            *(
                None
                if getattr(self, name) is None
                else np.broadcast_to(0.0, getattr(self, name).shape)
                for name in self.__slots__
            )
        )


class SpringNetwork:
    """Beam modes and contact points of a lattice, with their state.

    Parameters
    ----------
    lattice : Lattice
        The lattice.
    law : ContactLaw
        Contact law of broken facets.
    n_dofs : int
        Total number of DOFs (the cells' and any extra, such as plates').
    beam_eigenstrain : ndarray, optional
        (m,) axial eigenstrain of each beam at eigenstrain multiplier 1.
    foundation : Foundation, optional
        Springs tying DOFs to the ground (none by default). The attribute
        ``foundation`` may also be set after construction, before the first stage.
    """

    def __init__(
        self, lattice, law: ContactLaw, n_dofs: int, beam_eigenstrain=None, foundation=None
    ):
        self.lattice = lattice
        self.foundation: Foundation | None = foundation
        self.law = law
        self.n_dofs = n_dofs
        m = lattice.n_beams
        B = lattice.mode_operator
        self.beam_operator = sp.csr_matrix((B.data, B.indices, B.indptr), shape=(3 * m, n_dofs))
        self.beam_operator_t = self.beam_operator.T.tocsr()
        # k B: the mode forces in one product (rows of broken beams zeroed)
        self._force_operator = sp.csr_matrix(
            sp.diags(lattice.mode_stiffness.ravel()) @ self.beam_operator
        )
        self.beam_stiffness = lattice.mode_stiffness.ravel()
        self._set_pattern(0.0 if beam_eigenstrain is None else beam_eigenstrain)
        # mode deformations at which the beams carry no force besides the eigenstrain:
        # zero, until creep relaxes the forces (relax)
        self.beam_offset = None
        # the eigenstrain kept as a fixed part when the pattern changed (rebase_eigenstrain)
        self.reached_eigenstrain = None
        self.facet_points = ContactPoints.of_lattice(lattice, law)
        self.contacts = ContactSet(n_dofs)
        self.intact = np.ones(m, dtype=bool)
        self._active_stiffness = self.beam_stiffness.copy()  # zero for broken beams
        k = self.beam_stiffness
        self._compliance = 1.0 / k
        # strain per axial force, relative rotation per antisymmetric moment
        self._per_force = (
            1.0 / (k[0::3] * lattice.beam_length),
            ROTATION_PER_ANTISYMMETRIC_MODE / k[2::3],
        )
        cells = lattice.beam_cells
        self._incidence = sp.csr_matrix(  # (cells, beams)
            (np.ones(2 * m), (cells.ravel(), np.repeat(np.arange(m), 2))),
            shape=(lattice.n_cells, m),
        )

    def remove_beams(self, beams, *, contact: bool) -> None:
        """Mark `beams` broken; their facets become (open) contact points if `contact`."""
        beams = np.atleast_1d(np.asarray(beams, dtype=np.int64))
        self.intact[beams] = False
        modes = (3 * beams[:, None] + np.arange(3)).ravel()  # the beams' rows of B
        self._active_stiffness[modes] = 0.0
        # zero the entries of those rows of k B in place
        entries, _ = self._force_entries(modes)
        self._force_operator.data[entries] = 0.0
        if contact:
            ids = self.facet_points.of_beams(beams)
            offset = None
            if self.reached_eigenstrain is not None:  # the fixed part of the free opening
                offset = self.facet_points.shrinkage_opening(ids, self.reached_eigenstrain)
            self.contacts.add(self.facet_points.batch(ids, self.beam_eigenstrain), offset=offset)

    def rebase_eigenstrain(self, eta: float, beam_eigenstrain) -> None:
        """Keep the eigenstrain reached at multiplier `eta` as a fixed part and make
        `beam_eigenstrain` ((m,) or a scalar) the pattern per unit multiplier from now on,
        the multiplier restarting at 0.

        The eigenstrain reached moves into the references (the beams' offsets, the
        contact points' gap offsets, and the offsets of the contact points that breaks
        create later), so that every spring force at `eta` equals its force at
        multiplier 0 afterwards: a stage of a history that is not proportional in space
        (a drying whose profile changes) follows the new pattern from the state
        reached.
        """
        if eta:  # the eigenstrain reached, kept
            reached = eta * self.beam_eigenstrain
            if self.reached_eigenstrain is not None:
                reached = reached + self.reached_eigenstrain
            self.reached_eigenstrain = reached
            fixed = eta * self.beam_eigen
            self.beam_offset = fixed if self.beam_offset is None else self.beam_offset + fixed
            self.contacts.offset = self.contacts.offset + eta * self.contacts.eigen
        self._set_pattern(beam_eigenstrain)
        c = self.contacts
        facet = c.beam >= 0
        eigen = np.zeros(len(c))  # plates: no shrinkage opening of their own
        eigen[facet] = self.facet_points.shrinkage_opening(c.ids[facet], self.beam_eigenstrain)
        c.eigen = eigen

    def _set_pattern(self, beam_eigenstrain) -> None:
        """Make `beam_eigenstrain` ((m,) or a scalar) the beams' eigenstrain per unit
        multiplier, and its axial mode deformations ``eps l`` the beams' ``beam_eigen``."""
        m = self.lattice.n_beams
        pattern = np.broadcast_to(np.asarray(beam_eigenstrain, dtype=float), (m,)).copy()
        self.beam_eigenstrain = pattern
        self.beam_eigen = np.zeros(3 * m)
        self.beam_eigen[0::3] = pattern * self.lattice.beam_length

    def soften_beams(self, beams, ratio) -> None:
        """Multiply the stiffness of intact `beams` by `ratio` in (0, 1): one per beam for
        its three modes, or (k, 3) one per beam and mode: a tooth of a softening law
        (:mod:`.laws`)."""
        beams = np.atleast_1d(np.asarray(beams, dtype=np.int64))
        ratio = np.asarray(ratio, dtype=float)
        if ratio.ndim < 2:  # the three modes alike
            ratio = np.broadcast_to(ratio, beams.shape)[:, None]
        per_mode = np.broadcast_to(ratio, (len(beams), 3))
        modes = (3 * beams[:, None] + np.arange(3)).ravel()
        scale = per_mode.ravel()
        self._active_stiffness[modes] *= scale
        self._compliance[modes] /= scale
        self._per_force[0][beams] /= per_mode[:, 0]
        self._per_force[1][beams] /= per_mode[:, 2]
        entries, counts = self._force_entries(modes)
        self._force_operator.data[entries] *= np.repeat(scale, counts)

    def _force_entries(self, modes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The positions in ``k B``'s data of the entries of rows `modes`, and their counts."""
        operator = self._force_operator
        starts = operator.indptr[modes]
        counts = operator.indptr[modes + 1] - starts
        entries = np.repeat(starts - np.cumsum(counts) + counts, counts) + np.arange(counts.sum())
        return entries, counts

    @property
    def active_stiffness(self) -> np.ndarray:
        """(3 m,) the mode stiffnesses as they are now: zero for broken beams, reduced
        for softened ones (:meth:`soften_beams`)."""
        return self._active_stiffness

    def add_contacts(self, batch: ContactBatch, u: np.ndarray, eta: float, *, status: int) -> None:
        """Create the points of `batch` in `status`, unloaded at `u` and `eta`: their gaps
        zero and their tangential springs unstretched."""
        values = u[batch.dofs]
        normal = np.einsum("ij,ij->i", batch.normal, values)
        slide = np.einsum("ij,ij->i", batch.tangential, values)
        self.contacts.add(
            batch,
            status=status,
            offset=normal - eta * batch.shrinkage_opening,
            plastic_slip=slide,
        )

    def relax(self, u: np.ndarray, eta: float, factor: float) -> None:
        """Scale every spring force by `factor` at `u` and `eta` (creep relaxation).

        The references move (beam offsets, contact gap offsets, plastic slips) so that
        the displacements stay: the forces relax, the deformation does not.
        """
        forces = self.forces(u, eta)
        offset = (
            np.zeros(len(self.beam_stiffness)) if self.beam_offset is None else self.beam_offset
        )
        active = self._active_stiffness > 0
        shift = np.zeros_like(offset)
        shift[active] = (1.0 - factor) * forces.beam[active] / self._active_stiffness[active]
        self.beam_offset = offset + shift
        c = self.contacts
        closed = c.status != OPEN
        c.offset[closed] += (1.0 - factor) * forces.normal[closed] / c.normal_stiffness[closed]
        stick = c.status == STICK
        c.plastic_slip[stick] += (
            (1.0 - factor) * forces.tangential[stick] / c.tangential_stiffness[stick]
        )

    def in_intact_triangle(self, beam: int) -> bool:
        """Whether the two cells of `beam` have a common neighbour through intact beams.

        Such a beam is no bridge of the graph of intact beams: breaking it cannot set a
        piece loose (each beam ties all three DOFs of its cells), so the stiffness stays
        positive definite.
        """
        cells = self.lattice.beam_cells
        ends = []
        for cell in cells[beam]:
            beams = self._incidence.indices[
                self._incidence.indptr[cell] : self._incidence.indptr[cell + 1]
            ]
            beams = beams[self.intact[beams] & (beams != beam)]
            ends.append(cells[beams].sum(axis=1) - cell)
        return bool(np.intersect1d(*ends).size)

    def forces(self, u: np.ndarray, eta: float, *, offsets: bool = True) -> SpringForces:
        """Return the spring forces for displacements `u` and eigenstrain multiplier `eta`.

        Without `offsets` the references (plate gaps, plastic slips, relaxed forces) are
        left out: the response to a load increment.
        """
        beam = self._force_operator @ u
        if eta:
            beam -= eta * self._active_stiffness * self.beam_eigen
        if offsets and self.beam_offset is not None:
            beam -= self._active_stiffness * self.beam_offset
        c = self.contacts
        gap, slide = c.measures(u)
        if eta:
            gap -= eta * c.eigen
        if offsets:
            gap -= c.offset
        normal = np.where(c.status != OPEN, c.normal_stiffness * gap, 0.0)
        tangential = np.zeros(len(c))
        stick = c.status == STICK
        tangential[stick] = c.tangential_stiffness[stick] * (
            slide[stick] - (c.plastic_slip[stick] if offsets else 0.0)
        )
        slip = c.status == SLIP
        # Coulomb force s mu N, with N = -normal spring force
        tangential[slip] = -c.slip_sign[slip] * c.friction[slip] * normal[slip]
        ground = None
        if self.foundation is not None:
            ground = u[self.foundation.dofs]
            if offsets:
                ground = ground - self.foundation.reference
            ground = self.foundation.stiffness * ground
        return SpringForces(beam, normal, tangential, gap, slide, ground)

    def internal_force(self, forces: SpringForces) -> np.ndarray:
        """Return the (N,) nodal forces of the springs with `forces`."""
        c = self.contacts
        internal = (
            self.beam_operator_t @ forces.beam
            + c.normal_rows_t @ forces.normal
            + c.tangential_rows_t @ forces.tangential
        )
        if forces.ground is not None:
            internal[self.foundation.dofs] += forces.ground
        return internal

    def stored_energy(self, forces: SpringForces) -> float:
        """Return the elastic energy (J) of all springs with `forces`.

        A closed contact point stores ``N^2 / (2 k_n) + F_t^2 / (2 k_t)``, also while it
        slips (the elastic part of its slide).
        """
        beam = forces.beam
        energy = 0.5 * float(np.dot(beam * beam, self._compliance))
        c = self.contacts
        closed = c.status != OPEN
        energy += 0.5 * np.sum(forces.normal[closed] ** 2 / c.normal_stiffness[closed])
        energy += 0.5 * np.sum(forces.tangential[closed] ** 2 / c.tangential_stiffness[closed])
        if forces.ground is not None:
            energy += 0.5 * float(np.sum(forces.ground**2 / self.foundation.stiffness))
        return float(energy)

    def assemble(self, *, without=None) -> sp.csc_matrix:
        """Return the full (N, N) symmetric stiffness of the active springs.

        `without`: contact points to leave out (as if open).
        """
        c = self.contacts
        status = c.status
        if without is not None and len(without):
            status = status.copy()
            status[without] = OPEN
        families = [
            (self.beam_operator, self._active_stiffness),
            (c.normal_rows, c.normal_stiffness * (status != OPEN)),
            (c.tangential_rows, c.tangential_stiffness * (status == STICK)),
        ]
        matrix = sp.csc_matrix((self.n_dofs, self.n_dofs))
        for operator, weight in families:
            if operator.shape[0]:
                matrix = matrix + spring_stiffness(operator, weight)
        if self.foundation is not None:
            matrix = matrix + self.foundation.matrix(self.n_dofs)
        return sp.csc_matrix(matrix)

    def beam_measures(self, forces_a: SpringForces, forces_b: SpringForces):
        """Affine mechanical strain and relative rotation of the beams, from mode forces.

        Returns ``((strain_a, strain_b), (rotation_a, rotation_b))`` (valid for intact
        beams only: the forces of broken ones are zero).
        """
        (strain_a, rotation_a), (strain_b, rotation_b) = (
            self.beam_measures_of(forces.beam) for forces in (forces_a, forces_b)
        )
        return (strain_a, strain_b), (rotation_a, rotation_b)

    def beam_measures_of(self, mode_forces: np.ndarray):
        """Mechanical strain ``N / (k_0 l)`` and relative rotation ``-sqrt2 M_a / k_2``
        of the beams from their (3 m,) mode forces."""
        return mode_forces[0::3] * self._per_force[0], mode_forces[2::3] * self._per_force[1]
