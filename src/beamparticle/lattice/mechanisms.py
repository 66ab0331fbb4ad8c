"""Mechanisms of a cracked lattice: parts that can move without deforming any spring.

When the stiffness of the current state is singular, something can move freely. The
connectivity of intact beams alone does not say what: a piece may hang on one contact
point (which holds it along one direction only), a sliding contact holds nothing
along its tangent, a plate touching the beam at one point can turn about it. The
analysis here finds the motions themselves:

1. the cells linked by intact beams form rigid *bodies* (a beam ties all three DOFs of
   its two cells, so a connected set of beams moves only rigidly when no beam
   deforms); the extra DOFs of the model (plates) are rigid bodies of three DOFs;
2. every other spring of the state (closed contact points: normal rows; sticking ones:
   tangential rows), every prescribed DOF and every DOF tied to the ground (a
   foundation: the substrate of a skin, the hinge of a plate) is a row constraining the
   rigid motions
   ``(a, b, omega)`` of the bodies it touches;
3. the null space of those rows, body group by body group (groups of bodies linked by
   rows), is the set of mechanisms: each null vector moves some bodies without
   deforming anything.

The result names the cells and extra DOFs of each mechanism, so that the solver can
release a small loose fragment and report a large one truthfully.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from beamparticle.lattice.backends import SingularMatrixError
from beamparticle.lattice.contact import OPEN, STICK
from beamparticle.lattice.model import cell_dofs

__all__ = [
    "Mechanism",
    "NoLoadPathError",
    "RunawayMotionError",
    "find_mechanisms",
    "intact_bodies",
    "runaway_motion",
]

#: singular values below this fraction of the largest of a group are zero
_RANK_TOLERANCE = 1e-9
#: a row whose rigid-motion image is this small against the row itself links nothing
_ROUND_OFF = 1e-10
#: a body takes part in a null vector when its (scaled) motion exceeds this
_MOTION_TOLERANCE = 1e-6


class NoLoadPathError(SingularMatrixError):
    """A free motion that leaves nothing to carry the load: the loading plate, or the
    part of the specimen under it, can move freely (the beam broke through, or the
    plate let go of it for good)."""


class RunawayMotionError(SingularMatrixError):
    """A solved state that moves parts of the lattice further than a small-displacement
    model allows (:func:`runaway_motion`): a free motion the factorisation's pivots did
    not flag. ``mechanism`` holds what moved."""

    def __init__(self, message: str, mechanism: Mechanism):
        super().__init__(message)
        self.mechanism = mechanism


@dataclass(frozen=True)
class Mechanism:
    """Cells and extra DOFs that can move together without deforming any spring.

    ``cells`` the cells moving, ``extra_bodies`` the indices of the extra rigid bodies
    (plates: extra DOFs ``3 n + 3 q ... + 2`` for body q), ``links`` the number of
    constraint rows (contact directions, prescribed DOFs) on them, ``freedoms`` the
    number of independent motions, ``pieces`` the number of pieces of cells (linked by
    intact beams) that move.
    """

    cells: np.ndarray
    extra_bodies: np.ndarray
    links: int
    freedoms: int
    pieces: int = 1

    def describe(self, lattice, body_names=()) -> str:
        """Return a sentence saying what can move and where (m)."""
        parts = []
        if self.cells.size:
            x = lattice.positions[self.cells, 0]
            y = lattice.positions[self.cells, 1]
            parts.append(
                f"{self.cells.size} cells in {self.pieces} piece(s) at x = "
                f"{x.min():.4g}-{x.max():.4g} m, y = {y.min():.4g}-{y.max():.4g} m"
            )
        for body in self.extra_bodies:
            name = body_names[body] if body < len(body_names) else f"extra body {body}"
            parts.append(f"the {name}")
        held = f"held by {self.links} contact or support direction(s)"
        return f"{' and '.join(parts)} {held}, free to move in {self.freedoms} way(s)"


def intact_bodies(network) -> tuple[int, np.ndarray]:
    """Return the number of bodies of cells linked by intact beams and each cell's body."""
    lattice = network.lattice
    n = lattice.n_cells
    links = lattice.beam_cells[network.intact]
    graph = sp.coo_matrix((np.ones(len(links)), (links[:, 0], links[:, 1])), shape=(n, n))
    return connected_components(graph, directed=False)


def _rigid_maps(lattice, body: np.ndarray, n_bodies: int, n_dofs: int, extra_scale: float):
    """The (N, 3 n_bodies) map from body motions ``(a, b, omega L)`` to the DOFs.

    A rotation is scaled by the body's size L so that the three columns of a body share
    the unit of length; extra bodies (three DOFs each) map one to one.
    """
    n = lattice.n_cells
    positions = lattice.positions
    counts = np.bincount(body, minlength=n_bodies)
    centre = (
        np.column_stack([np.bincount(body, positions[:, k], minlength=n_bodies) for k in (0, 1)])
        / np.maximum(counts, 1)[:, None]
    )
    arm = positions - centre[body]
    radius = np.sqrt(np.bincount(body, (arm**2).sum(axis=1), minlength=n_bodies))
    size = np.maximum(radius / np.sqrt(np.maximum(counts, 1)), 1e-3 * extra_scale)
    scale = 1.0 / size[body]
    cells = np.arange(n)
    rows = np.concatenate([3 * cells, 3 * cells, 3 * cells + 1, 3 * cells + 1, 3 * cells + 2])
    cols = np.concatenate([3 * body, 3 * body + 2, 3 * body + 1, 3 * body + 2, 3 * body + 2])
    values = np.concatenate([np.ones(n), -arm[:, 1] * scale, np.ones(n), arm[:, 0] * scale, scale])
    extra = n_dofs - 3 * n
    extra_rows = 3 * n + np.arange(extra)
    extra_cols = 3 * n_bodies + np.arange(extra)
    extra_values = np.where(np.arange(extra) % 3 == 2, 1.0 / extra_scale, 1.0)
    return sp.csr_matrix(
        (
            np.concatenate([values, extra_values]),
            (np.concatenate([rows, extra_rows]), np.concatenate([cols, extra_cols])),
        ),
        shape=(n_dofs, 3 * n_bodies + extra),
    )


def find_mechanisms(
    network, prescribed: np.ndarray, *, without=None, rank_tolerance: float = _RANK_TOLERANCE
) -> list[Mechanism]:
    """Return the mechanisms of the current state of `network` with `prescribed` DOFs.

    An empty list means the springs and prescribed DOFs hold every rigid motion (a
    singular stiffness then comes from round-off, not from a mechanism). `without`:
    contact points to leave out (as if open). `rank_tolerance`: constraint directions
    weaker than this fraction of the strongest of a group hold nothing (raise it to
    find the *near*-mechanisms of an ill-conditioned state: parts held only through
    nearly parallel contact directions, such as two halves of a beam broken through
    that touch at a few points).
    """
    lattice = network.lattice
    n, n_dofs = lattice.n_cells, network.n_dofs
    n_bodies, body = intact_bodies(network)
    n_extra = (n_dofs - 3 * n) // 3
    length = float(np.median(lattice.beam_length))
    maps = _rigid_maps(lattice, body, n_bodies, n_dofs, length)
    c = network.contacts
    status = c.status
    if without is not None and len(without):
        status = status.copy()
        status[without] = OPEN
    constraints = [c.normal_rows[status != OPEN], c.tangential_rows[status == STICK]]
    prescribed = np.asarray(prescribed, dtype=np.int64)
    if getattr(network, "foundation", None) is not None:
        # a spring to the ground holds its DOF (however soft: it is no free motion)
        prescribed = np.union1d(prescribed, network.foundation.dofs)
    constraints.append(
        sp.csr_matrix(
            (np.ones(len(prescribed)), (np.arange(len(prescribed)), prescribed)),
            shape=(len(prescribed), n_dofs),
        )
    )
    constraint = sp.vstack(constraints, format="csr")
    rows = sp.csr_matrix(constraint @ maps)
    # rows between two cells of one body vanish (to round-off) on rigid motions: what is
    # left links bodies, or grounds them
    size = np.sqrt(np.asarray(constraint.multiply(constraint).sum(axis=1)).ravel())
    mapped = np.sqrt(np.asarray(rows.multiply(rows).sum(axis=1)).ravel())
    rows = rows[np.flatnonzero(mapped > _ROUND_OFF * size)]
    n_columns = 3 * (n_bodies + n_extra)
    all_bodies = n_bodies + n_extra
    # bodies linked by rows form groups; a mechanism lies within one group
    coo = rows.tocoo()
    owner = coo.col // 3
    first = np.full(rows.shape[0], -1)
    np.maximum.at(first, coo.row, owner)
    graph = sp.coo_matrix(
        (np.ones(len(owner)), (first[coo.row], owner)), shape=(all_bodies, all_bodies)
    )
    _, group = connected_components(graph, directed=False)
    columns_of_body = np.arange(n_columns).reshape(-1, 3)
    mechanisms = []
    rows_csc = rows.tocsc()
    for g in np.unique(group):
        members = np.flatnonzero(group == g)
        columns = columns_of_body[members].ravel()
        block = rows_csc[:, columns]
        used = np.flatnonzero(np.diff(block.tocsr().indptr))
        dense = block[used].toarray() if used.size else np.zeros((0, len(columns)))
        if dense.shape[0]:
            dense /= np.linalg.norm(dense, axis=1, keepdims=True)
            _, singular, vt = np.linalg.svd(dense, full_matrices=True)
            rank = int(np.count_nonzero(singular > rank_tolerance * singular[0]))
        else:
            vt, rank = np.eye(len(columns)), 0
        null = vt[rank:].T
        if null.shape[1] == 0:
            continue
        motion = np.linalg.norm(null.reshape(len(members), 3, -1), axis=1).max(axis=1)
        moves = motion > _MOTION_TOLERANCE
        moving = members[moves]
        cells = np.flatnonzero(np.isin(body, moving[moving < n_bodies]))
        extra = moving[moving >= n_bodies] - n_bodies
        # the rows that hold the moving bodies (contact directions, supports)
        touching = np.abs(dense.reshape(len(dense), len(members), 3)[:, moves]).max(axis=(1, 2))
        links = int(np.count_nonzero(touching > 0)) if dense.shape[0] else 0
        pieces = int(np.count_nonzero(moving < n_bodies))
        mechanisms.append(Mechanism(cells, extra, links, null.shape[1], pieces))
    return mechanisms


def runaway_motion(network, u: np.ndarray, bound: float) -> RunawayMotionError | None:
    """The error naming the parts that displacement `u` moves further than `bound` (m),
    or None if no cell moves that far.

    No state of a small-displacement model moves a cell by as much as the specimen's
    smallest side (the bound the fracture solver uses). A state that does is a free
    motion held only by what holds nothing to speak of, which the pivots of the
    factorisation do not flag: the hinge springs of the plates (whose stiffness keeps
    the pivots regular), nearly parallel contact directions, the non-symmetric coupling
    of slipping points. What moves is the pieces (cells linked by intact beams) with a
    cell beyond the bound, whole: a piece moves rigidly. The contact points closed on
    them are counted as what holds them.
    """
    lattice = network.lattice
    n = lattice.n_cells
    translation = np.hypot(u[0 : 3 * n : 3], u[1 : 3 * n : 3])
    far = translation > bound
    if not far.any():
        return None
    _, body = intact_bodies(network)
    moving = np.unique(body[far])
    cells = np.flatnonzero(np.isin(body, moving))
    c = network.contacts
    links = int(np.count_nonzero(c.status[c.touching(cell_dofs(cells))] != OPEN))
    mechanism = Mechanism(cells, np.zeros(0, dtype=np.int64), links, 1, len(moving))
    return RunawayMotionError(
        f"a state moved a cell by {translation.max():.3g} m, more than {bound:.3g} m (the "
        "lattice's smallest side): a free motion held only by the plates' hinge springs "
        "or round-off",
        mechanism,
    )
