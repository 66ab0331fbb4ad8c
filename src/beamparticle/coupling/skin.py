"""The shrinkage of a drying skin relative to its substrate, from a drying through the depth.

A face dries; the skin is the layer of depth ``h`` under it. Its in-plane shrinkage
*relative to the substrate just beneath* drives the cracking of a bonded skin (the
substrate shrinks too, carrying the skin along): at time ``t``

    eps_skin(t) = (1/h) int_0^h eps_sh(z, t) dz  -  eps_sh(h, t)

with ``z`` the depth below the face and ``eps_sh`` the FE drying shrinkage strain
(negative: contraction). The mean over the depth is the trapezoidal rule on
`n_points` depths. A free skin (no restraint) is loaded by the same relative
strain in this model: only the relative part strains the skin against what it is
tied to.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import trapezoid  # numpy's needs numpy 2.0

__all__ = ["SkinShrinkage", "skin_shrinkage_history"]


@dataclass(frozen=True)
class SkinShrinkage:
    """Shrinkage history of a skin: at each of the ``times`` (s), the mean strain of the
    skin ``skin``, the strain of the substrate just beneath it ``substrate`` and their
    difference ``relative = skin - substrate`` (all (k,), negative in contraction)."""

    times: np.ndarray
    skin: np.ndarray
    substrate: np.ndarray

    @property
    def relative(self) -> np.ndarray:
        return self.skin - self.substrate

    def at(self, time: float) -> float:
        """The relative strain at `time` (s), linear between the times."""
        return float(np.interp(time, self.times, self.relative))

    def columns(self) -> dict[str, np.ndarray]:
        """The history as the columns of ``skin_shrinkage.csv``."""
        return {
            "time_s": self.times,
            "skin_strain": self.skin,
            "substrate_strain": self.substrate,
            "relative_strain": self.relative,
        }


def skin_shrinkage_history(
    drying, times, *, skin_depth: float, face_y: float, x: float, n_points: int = 41
) -> SkinShrinkage:
    """Return the skin shrinkage of `drying` (a result with ``shrinkage_strain_at(points,
    time)``, such as :class:`~beamparticle.drying.DryingResult`) at `times` (s).

    The section dries through its face at ``y = face_y`` (m); depths are sampled along
    the vertical line at `x` (m).

    >>> class Linear:  # eps_sh = -1e-3 (1 - z / 0.01): a linear profile through 10 mm
    ...     def shrinkage_strain_at(self, points, time):
    ...         depth = 0.1 - np.asarray(points)[:, 1]
    ...         return -1e-3 * np.clip(1 - depth / 0.01, 0, 1)
    >>> history = skin_shrinkage_history(Linear(), [1.0], skin_depth=0.005, face_y=0.1, x=0.0)
    >>> [round(float(v[0]), 12) for v in (history.skin, history.substrate, history.relative)]
    [-0.00075, -0.0005, -0.00025]
    """
    if not skin_depth > 0:
        raise ValueError(f"skin_depth must be positive, got {skin_depth}")
    depth = np.linspace(0.0, skin_depth, n_points)
    points = np.column_stack([np.full(n_points, x), face_y - depth])
    beneath = np.array([[x, face_y - skin_depth]])
    times = np.asarray(times, dtype=float)
    skin = np.empty(times.shape)
    substrate = np.empty(times.shape)
    for k, time in enumerate(times):  # a few hundred times, not cells: no hot path
        strain = drying.shrinkage_strain_at(points, time)
        skin[k] = trapezoid(strain, depth) / skin_depth
        substrate[k] = drying.shrinkage_strain_at(beneath, time)[0]
    return SkinShrinkage(times, skin, substrate)
