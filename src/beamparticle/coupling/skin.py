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

Where the edges of the face dry as well (the sides of the specimen), the shrinkage
varies in the plane: a section across the patch through the depth, drying through its
face and its sides, gives the profile of the relative shrinkage across the patch
(:func:`skin_shrinkage_profiles`), and :class:`InPlaneSkinShrinkage` adds the excess of
the drying edges of both directions to the face's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import trapezoid  # numpy's needs numpy 2.0

__all__ = [
    "SkinShrinkage",
    "skin_shrinkage_history",
    "SkinProfiles",
    "skin_shrinkage_profiles",
    "InPlaneSkinShrinkage",
]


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
    times = np.asarray(times, dtype=float)
    skin, substrate = _skin_and_substrate(
        drying.shrinkage_strain_at, times, skin_depth, face_y, np.array([x]), n_points
    )
    return SkinShrinkage(times, skin[:, 0], substrate[:, 0])


def _skin_and_substrate(strain_at, times, skin_depth, face_y, positions, n_points):
    """(k, n) mean skin strain and substrate strain on the vertical lines at `positions`."""
    if not skin_depth > 0:
        raise ValueError(f"skin_depth must be positive, got {skin_depth}")
    depth = np.linspace(0.0, skin_depth, n_points)
    n = len(positions)
    points = np.column_stack([np.repeat(positions, n_points), np.tile(face_y - depth, n)])
    beneath = np.column_stack([positions, np.full(n, face_y - skin_depth)])
    skin = np.empty((len(times), n))
    substrate = np.empty((len(times), n))
    for k, time in enumerate(times):  # a few hundred times, not cells: no hot path
        strain = strain_at(points, time).reshape(n, n_points)
        skin[k] = trapezoid(strain, depth, axis=1) / skin_depth
        substrate[k] = strain_at(beneath, time)
    return skin, substrate


@dataclass(frozen=True)
class SkinProfiles:
    """The skin shrinkage across a section that dries through its sides as well as its
    face: at the ``times`` (k,) (s) and the ``positions`` (n,) along the section (m,
    increasing), the mean strain of the skin over its depth ``skin`` (k, n) and the
    strain of the substrate just beneath it ``substrate`` (k, n); ``far_position`` (m)
    the position farthest from the drying sides."""

    times: np.ndarray
    positions: np.ndarray
    skin: np.ndarray
    substrate: np.ndarray
    far_position: float

    def skin_at(self, coordinates, time: float) -> np.ndarray:
        """The skin's mean strain at `coordinates` (m) along the section at `time` (s),
        linear in time between the times and in space between the positions."""
        return self._at(self.skin, coordinates, time)

    def far_substrate_at(self, time: float) -> float:
        """The substrate's strain at the position farthest from the drying sides."""
        return float(self._at(self.substrate, [self.far_position], time)[0])

    def _at(self, values, coordinates, time):
        if len(self.times) == 1:
            return np.interp(np.asarray(coordinates, dtype=float), self.positions, values[0])
        k = int(np.clip(np.searchsorted(self.times, time) - 1, 0, len(self.times) - 2))
        t0, t1 = self.times[k], self.times[k + 1]
        theta = float(np.clip((time - t0) / (t1 - t0), 0.0, 1.0))
        row = (1.0 - theta) * values[k] + theta * values[k + 1]
        return np.interp(np.asarray(coordinates, dtype=float), self.positions, row)

    def columns(self, times) -> dict[str, np.ndarray]:
        """The profiles at the stored `times` nearest the given ones (s), one row per
        time and position."""
        rows = [int(np.argmin(np.abs(self.times - t))) for t in times]
        n = len(self.positions)
        return {
            "time_s": np.repeat(self.times[rows], n),
            "position_m": np.tile(self.positions, len(rows)),
            "skin_strain": self.skin[rows].ravel(),
            "substrate_strain": self.substrate[rows].ravel(),
        }


def skin_shrinkage_profiles(
    drying,
    times,
    *,
    skin_depth: float,
    face_y: float,
    positions,
    far_position: float,
    n_points: int = 41,
) -> SkinProfiles:
    """Return the skin shrinkage of `drying` at `times` (s) on the vertical lines at
    `positions` (m) of its section (a section through the depth, drying through its
    face at ``y = face_y`` and through one or both of its sides; `far_position` (m) the
    position farthest from them)."""
    times = np.asarray(times, dtype=float)
    positions = np.asarray(positions, dtype=float)
    skin, substrate = _skin_and_substrate(
        drying.shrinkage_strain_at, times, skin_depth, face_y, positions, n_points
    )
    return SkinProfiles(times, positions, skin, substrate, float(far_position))


@dataclass(frozen=True)
class InPlaneSkinShrinkage:
    """The skin's shrinkage relative to its substrate over a patch whose edges dry as
    well as its face.

    With ``S_f(t)``, ``B_f(t)`` and ``R_f = S_f - B_f`` the skin's mean strain, the
    substrate's strain beneath it and the relative strain where the face alone dries
    (:class:`SkinShrinkage`), and ``S_x(x, t)``, ``B_x(t)`` the skin's mean strain
    across the section along x that dries through the patch's drying edges and the
    substrate's strain at its point farthest from them (:class:`SkinProfiles`; the
    same along y; None where neither edge of a direction dries):

        R(x, y, t) = R_f + (S_x(x) - S_f) - (B_x - B_f) + (S_y(y) - S_f) - (B_y - B_f)

    each drying edge adding its excess over the face. The skin shrinks against the
    substrate as it is farthest from the drying edges: the model's substrate is rigid
    (it shrinks, carrying the skin's foundation along, but does not deform), so a
    substrate shrinkage that varies in the plane has no displacement to follow, and its
    part that the edges reach least is the reference. The skin near a drying edge,
    drier through its depth, then pulls against the skin beside it and the foundation.
    Where one direction's edges dry, ``R`` is the 2D drying of its section; at a
    corner where both do, the sum of the two excesses is an approximation (the drying
    is nonlinear: superposition is not exact).
    """

    face: SkinShrinkage
    across_x: SkinProfiles | None = None
    across_y: SkinProfiles | None = None

    def at(self, points, time: float) -> np.ndarray:
        """The relative strain (n,) at `points` (n, 2) of the patch (m) at `time` (s)."""
        points = np.asarray(points, dtype=float)
        strain = np.full(len(points), self.face.at(time))
        for profiles, axis in ((self.across_x, 0), (self.across_y, 1)):
            if profiles is not None:
                strain += self._excess(profiles, points[:, axis], time)
        return strain

    def _excess(self, profiles: SkinProfiles, coordinates, time: float) -> np.ndarray:
        face = self.face
        skin = float(np.interp(time, face.times, face.skin))
        substrate = float(np.interp(time, face.times, face.substrate))
        return (profiles.skin_at(coordinates, time) - skin) - (
            profiles.far_substrate_at(time) - substrate
        )

    def along(self, name: str, time: float) -> tuple[np.ndarray, np.ndarray]:
        """(positions, relative strain) along the section `name` (``across_x`` or
        ``across_y``) at `time`, far from the other direction's edges."""
        profiles = getattr(self, name)
        excess = self._excess(profiles, profiles.positions, time)
        return profiles.positions, self.face.at(time) + excess
