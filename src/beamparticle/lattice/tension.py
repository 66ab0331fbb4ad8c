"""Uniaxial tension of a lattice specimen pulled by its end faces, and where it cracks.

The cells touching the left face are held in x, those touching the right face move by
the imposed displacement; one cell of each face (the one nearest mid-height) is held in
y, so that the two parts stay supported once the specimen is cracked through. The force
is the sum of the reactions on the right face, the displacement that of its first cell.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from beamparticle.lattice.model import Lattice, dof
from beamparticle.lattice.stages import FractureResult, Stage
from beamparticle.stopping import StopReason

__all__ = ["CrackGeometry", "crack_band", "crack_geometry", "tension_stage"]


def tension_stage(
    lattice: Lattice,
    end: float,
    *,
    rate_sign: float = 1.0,
    name: str = "tension",
    stop_force_fraction: float | None = None,
) -> Stage:
    """Return the displacement-controlled stage pulling the right face along x to `end` (m).

    ``rate_sign = -1`` pushes instead (compression).
    """
    left, right = lattice.face_cells("left"), lattice.face_cells("right")
    middle = lattice.positions[:, 1].mean()
    hold = [
        faces[np.argmin(np.abs(lattice.positions[faces, 1] - middle))] for faces in (left, right)
    ]
    prescribed = np.r_[dof(left, "ux"), dof(right, "ux"), dof(hold, "uy")]
    rate = np.r_[np.zeros(len(left)), np.ones(len(right)), 0.0, 0.0]
    force = np.zeros(lattice.n_dofs)
    force[dof(right, "ux")] = 1.0
    elongation = np.zeros(lattice.n_dofs)
    elongation[dof(right[:1], "ux")] = 1.0
    return Stage(
        name,
        prescribed,
        rate_sign * rate,
        end=end,
        displacement_measure=elongation,
        force_measure=force,
        stop_force_fraction=stop_force_fraction,
        end_reason=StopReason.MAX_DISPLACEMENT,
    )


def crack_band(lattice: Lattice, result: FractureResult) -> tuple[float, float, float]:
    """Return the crack position (median x of broken beams), band width and coverage (m, m, -).

    The band width is the interquartile range of the broken beams' x; the coverage is
    the fraction of the height spanned by broken beams within one band width.
    """
    broken = np.flatnonzero(~result.intact)
    if broken.size == 0:
        return float("nan"), float("nan"), 0.0
    centre = lattice.positions[lattice.beam_cells[broken]].mean(axis=1)
    position = float(np.median(centre[:, 0]))
    q1, q3 = np.percentile(centre[:, 0], [25, 75])
    width = float(q3 - q1)
    near = np.abs(centre[:, 0] - position) <= max(width, 1e-12) * 2
    ymin, ymax = lattice.specimen.bounds[1], lattice.specimen.bounds[3]
    coverage = float(np.ptp(centre[near, 1]) / (ymax - ymin)) if near.any() else 0.0
    return position, width, coverage


@dataclass(frozen=True)
class CrackGeometry:
    """The facets of the removed beams of a specimen pulled along x, over its height.

    Attributes
    ----------
    facets_over_section : float
        Their length over the height: the crack's area over the section it cuts.
    projected_over_section : float
        Their length projected on the section (on y), over the height: 1 for one crack
        through it, more where it branches or two cracks overlap, less if it is not
        through.
    tortuosity : float
        The first over the second: the crack's area over its projected area (1 for
        facets all across the pull, ``pi / 2`` for facets of random directions).
    """

    facets_over_section: float
    projected_over_section: float
    tortuosity: float


def crack_geometry(lattice: Lattice, removed: np.ndarray, height: float) -> CrackGeometry:
    """The geometry of the crack of the `removed` beams (mask) of a specimen of `height` (m)
    pulled along x. A beam's facet is normal to it: its projection on the section is
    its length times the x part of the beam's direction."""
    length = lattice.facet_length[removed]
    projected = length * np.abs(lattice.beam_direction[removed, 0])
    total, across = float(length.sum()), float(projected.sum())
    return CrackGeometry(
        facets_over_section=total / height,
        projected_over_section=across / height,
        tortuosity=total / across if across > 0 else float("nan"),
    )
