"""The beam-particle lattice: cells with 3 DOF linked by Euler-Bernoulli beams."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.sparse as sp
import shapely

from beamparticle.geometry.seeds import place_seeds
from beamparticle.geometry.specimen import Specimen, specimen_polygon
from beamparticle.geometry.tessellation import Tessellation, TessellationReport, tessellate
from beamparticle.lattice import beam
from beamparticle.lattice.kinematics import rigid_motion
from beamparticle.progress import NullProgress, Progress

__all__ = ["Lattice", "build_lattice", "dof", "cell_dofs", "extra_dofs", "DOF_PER_CELL"]

DOF_PER_CELL = 3
COMPONENTS = {"ux": 0, "uy": 1, "theta": 2}


def dof(cells, component: str) -> np.ndarray:
    """Return the global DOF indices of `component` (``ux``, ``uy``, ``theta``) of `cells`."""
    return DOF_PER_CELL * np.asarray(cells, dtype=np.int64) + COMPONENTS[component]


def cell_dofs(cells) -> np.ndarray:
    """Return the global DOFs ``ux, uy, theta`` of each of `cells`, cell after cell."""
    cells = np.asarray(cells, dtype=np.int64).reshape(-1)
    return (DOF_PER_CELL * cells[:, None] + np.arange(DOF_PER_CELL)).ravel()


def extra_dofs(lattice, bodies) -> np.ndarray:
    """Return the DOFs ``ux, uy, theta`` of extra rigid bodies `bodies` (indices: the
    plates of a test), three each after the cells' ``3 n``, body after body."""
    bodies = np.asarray(bodies, dtype=np.int64).reshape(-1)
    return (lattice.n_dofs + DOF_PER_CELL * bodies[:, None] + np.arange(DOF_PER_CELL)).ravel()


@dataclass(frozen=True)
class Lattice:
    """Cells (particles) at the Voronoi seeds and beams between neighbouring cells.

    All lengths in m, moduli in Pa. DOF ``3 c + (0, 1, 2)`` are ``ux, uy, theta`` of cell
    c. Beam k links ``beam_cells[k] = (i, j)`` with ``i < j``.

    Attributes
    ----------
    positions : ndarray
        (n, 2) seeds, the nodes of the beams.
    beam_cells : ndarray
        (m, 2) cells linked by each beam.
    facet_length : ndarray
        (m,) length h of the facet shared by the two cells (beam section height).
    facet_points : ndarray
        (m, 2, 2) end points of each beam's facet (contact points after failure).
    thickness : float
        Out-of-plane thickness t.
    beam_modulus, inertia_factor : float
        ``E_b`` and ``alpha`` of ``I = alpha t h^3 / 12`` (calibrated, see
        :mod:`beamparticle.lattice.calibration`).
    cells, cell_area : ndarray
        (n,) cell polygons and areas (m^2).
    specimen : shapely.Polygon
        The specimen polygon.
    report : TessellationReport
        Degenerate features met by the tessellation.
    """

    positions: np.ndarray
    beam_cells: np.ndarray
    facet_length: np.ndarray
    facet_points: np.ndarray
    thickness: float
    beam_modulus: float
    inertia_factor: float
    cells: np.ndarray
    cell_area: np.ndarray
    specimen: shapely.Polygon
    report: TessellationReport

    @classmethod
    def from_tessellation(
        cls,
        tessellation: Tessellation,
        *,
        thickness: float,
        beam_modulus: float,
        inertia_factor: float,
    ) -> Lattice:
        """Return the lattice of the beams of `tessellation`."""
        keep = tessellation.facet_is_beam
        return cls(
            positions=tessellation.seeds,
            beam_cells=tessellation.facet_cells[keep],
            facet_length=tessellation.facet_length[keep],
            facet_points=tessellation.facet_points[keep],
            thickness=thickness,
            beam_modulus=beam_modulus,
            inertia_factor=inertia_factor,
            cells=tessellation.cells,
            cell_area=tessellation.cell_area,
            specimen=tessellation.specimen,
            report=tessellation.report,
        )

    def with_properties(self, *, beam_modulus: float, inertia_factor: float) -> Lattice:
        """Return the same mesh with other beam properties."""
        return dataclasses.replace(self, beam_modulus=beam_modulus, inertia_factor=inertia_factor)

    @property
    def n_cells(self) -> int:
        return len(self.positions)

    @property
    def n_beams(self) -> int:
        return len(self.beam_cells)

    @property
    def n_dofs(self) -> int:
        return DOF_PER_CELL * self.n_cells

    @cached_property
    def beam_vector(self) -> np.ndarray:
        """(m, 2) vector from seed i to seed j (m)."""
        return self.positions[self.beam_cells[:, 1]] - self.positions[self.beam_cells[:, 0]]

    @cached_property
    def beam_length(self) -> np.ndarray:
        """(m,) seed distance l (m)."""
        return np.linalg.norm(self.beam_vector, axis=1)

    @cached_property
    def beam_direction(self) -> np.ndarray:
        """(m, 2) unit vector from seed i to seed j."""
        return self.beam_vector / self.beam_length[:, None]

    @property
    def beam_area(self) -> np.ndarray:
        """(m,) section area ``h t`` (m^2)."""
        return beam.section_area(self.facet_length, self.thickness)

    @property
    def beam_inertia(self) -> np.ndarray:
        """(m,) second moment of area ``alpha t h^3 / 12`` (m^4)."""
        return beam.section_inertia(self.facet_length, self.thickness, self.inertia_factor)

    @property
    def mode_stiffness(self) -> np.ndarray:
        """(m, 3) stiffness of the elongation and the two rotation modes of each beam."""
        return beam.mode_stiffness(
            self.beam_modulus, self.beam_area, self.beam_inertia, self.beam_length
        )

    @cached_property
    def beam_dofs(self) -> np.ndarray:
        """(m, 6) global DOFs ``ux_i, uy_i, th_i, ux_j, uy_j, th_j`` of each beam."""
        return cell_dofs(self.beam_cells).reshape(-1, 2 * DOF_PER_CELL)

    @cached_property
    def mode_operator(self) -> sp.csr_matrix:
        """Sparse (3 m, 3 n) map from DOFs to beam modes (rows ``3 k + mode``).

        Depends on geometry only; ``K = B^T diag(k) B`` with k the mode stiffnesses.
        """
        local = beam.mode_operator(self.beam_direction, self.beam_length)  # (m, 3, 6)
        rows = np.repeat(np.arange(3 * self.n_beams), 6)
        cols = np.repeat(self.beam_dofs[:, None, :], 3, axis=1).ravel()
        matrix = sp.csr_matrix(
            (local.ravel(), (rows, cols)), shape=(3 * self.n_beams, self.n_dofs)
        )
        matrix.eliminate_zeros()
        return matrix

    def point_displacement(self, points, owner, displacement) -> np.ndarray:
        """Return the (k, 2) displacements (m) of `points` moving with their cells `owner`
        (:func:`~beamparticle.lattice.kinematics.rigid_motion`) for the DOF vector
        `displacement` (the cells' 3 n entries first)."""
        return rigid_motion(points, owner, self.positions, displacement[: self.n_dofs])

    def cells_in_box(self, xmin: float, ymin: float, xmax: float, ymax: float) -> np.ndarray:
        """Return the indices of cells whose polygon intersects the box (m)."""
        return np.flatnonzero(shapely.intersects(self.cells, shapely.box(xmin, ymin, xmax, ymax)))

    def face_cells(self, face: str, *, tolerance: float | None = None) -> np.ndarray:
        """Return the cells touching the face ``bottom``, ``top``, ``left`` or ``right``."""
        xmin, ymin, xmax, ymax = self.specimen.bounds
        tol = tolerance if tolerance is not None else 1e-9 * max(xmax - xmin, ymax - ymin)
        bounds = shapely.bounds(self.cells)
        touches = {
            "left": bounds[:, 0] <= xmin + tol,
            "bottom": bounds[:, 1] <= ymin + tol,
            "right": bounds[:, 2] >= xmax - tol,
            "top": bounds[:, 3] >= ymax - tol,
        }
        return np.flatnonzero(touches[face])


def build_lattice(
    specimen: Specimen,
    cell_size: float,
    *,
    rng: np.random.Generator,
    beam_modulus: float,
    inertia_factor: float,
    min_distance_factor: float = 0.7,
    progress: Progress | None = None,
) -> Lattice:
    """Return a random lattice of `specimen` with mean cell size `cell_size` (m).

    Seeds by random sequential addition (:func:`~beamparticle.geometry.seeds.place_seeds`),
    Voronoi cells clipped to the specimen, beams across the shared facets.
    """
    task = (progress or NullProgress()).start("lattice", total=3)
    polygon = specimen_polygon(specimen)
    seeds = place_seeds(polygon, cell_size, rng=rng, min_distance_factor=min_distance_factor)
    task.advance(seeds=len(seeds))
    tessellation = tessellate(seeds, polygon, cell_size=cell_size)
    task.advance(cells=len(seeds))
    lattice = Lattice.from_tessellation(
        tessellation,
        thickness=specimen.thickness,
        beam_modulus=beam_modulus,
        inertia_factor=inertia_factor,
    )
    _ = lattice.mode_operator  # built once here, where the progress shows it
    task.advance(cells=lattice.n_cells, beams=lattice.n_beams)
    task.close()
    return lattice
