"""The cracks of a plan-view lattice as segments with openings, for drawing and measuring.

Each broken beam's facet is a crack segment (its two end points, m); its opening is
the mean normal gap of the facet's two contact points (m; negative gaps, closed
points, count as 0), as in :class:`~beamparticle.lattice.stages.StageEnd`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["SurfaceCracks", "surface_cracks"]


@dataclass(frozen=True)
class SurfaceCracks:
    """Broken facets of a state: ``beams`` (k,), ``segments`` (k, 2, 2) m, ``openings``
    (k,) m, ``lengths`` (k,) m."""

    beams: np.ndarray
    segments: np.ndarray
    openings: np.ndarray
    lengths: np.ndarray

    @property
    def count(self) -> int:
        return int(self.beams.size)

    def length_density(self, area: float) -> float:
        """Crack length per unit area (m/m^2) of a patch of `area` (m^2)."""
        return float(self.lengths.sum() / area)

    def mean_opening(self) -> float:
        """Length-weighted mean opening (m); 0 without cracks."""
        total = self.lengths.sum()
        return float(self.openings @ self.lengths / total) if total > 0 else 0.0

    def columns(self) -> dict[str, np.ndarray]:
        """The cracks as the columns of ``crack_openings.csv`` (SI units)."""
        middle = self.segments.mean(axis=1)
        return {
            "beam": self.beams,
            "x_m": middle[:, 0],
            "y_m": middle[:, 1],
            "length_m": self.lengths,
            "opening_m": self.openings,
        }


def surface_cracks(lattice, intact: np.ndarray, facet_gap: np.ndarray) -> SurfaceCracks:
    """Return the broken facets of a state: `intact` (m,), `facet_gap` (2 m,) the gaps
    of the facet points (NaN where no contact point exists)."""
    beams = np.flatnonzero(~np.asarray(intact))
    gaps = np.asarray(facet_gap, dtype=float).reshape(-1, 2)[beams]
    openings = np.nan_to_num(np.clip(gaps, 0.0, None), nan=0.0).mean(axis=1)
    return SurfaceCracks(
        beams=beams,
        segments=lattice.facet_points[beams],
        openings=openings,
        lengths=lattice.facet_length[beams],
    )
