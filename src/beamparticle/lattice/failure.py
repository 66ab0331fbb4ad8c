"""Brittle beam failure: the strain + rotation criterion and its first crossing.

A beam breaks, fully and at once, when

    P = (<eps>+ / eps_cr)^p + (|dtheta| / theta_cr)^q >= 1

with ``eps`` the mechanical axial strain (total minus eigenstrain: shrinkage alone
does not break a free beam), ``<.>+`` its positive part (compression does not break
beams), ``dtheta = theta_j - theta_i`` the relative rotation of the two cells (rad).
Defaults ``p = 2``, ``q = 1``. The thresholds are the same for all beams by default;
``threshold_weibull_modulus`` gives each beam a random factor on both thresholds, from a
Weibull law of unit mean.

For a fixed state the strain and rotation are affine in the load parameter, and for
``p, q >= 1`` the index ``P`` is then a convex function of it: the set where ``P < 1``
is an interval, so the first crossing after the current load is unique and is found by
bisection on the maximum of ``P`` over the beams, dropping the beams that cannot cross
first as the bracket shrinks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import gamma

__all__ = ["FailureCriterion", "weibull_factors"]


def weibull_factors(n: int, modulus: float, *, rng: np.random.Generator) -> np.ndarray:
    """Return `n` random threshold factors from a Weibull law of shape `modulus` and mean 1."""
    return rng.weibull(modulus, size=n) / gamma(1.0 + 1.0 / modulus)


@dataclass(frozen=True)
class FailureCriterion:
    """Thresholds (scalars or one per beam) and exponents of the failure criterion.

    Attributes
    ----------
    critical_strain : float or ndarray
        ``eps_cr``, axial tensile strain at failure in pure tension.
    critical_rotation : float or ndarray
        ``theta_cr`` (rad), relative rotation at failure in pure bending.
    strain_exponent, rotation_exponent : float
        ``p`` and ``q`` (at least 1).
    """

    critical_strain: np.ndarray | float
    critical_rotation: np.ndarray | float
    strain_exponent: float = 2.0
    rotation_exponent: float = 1.0

    def __post_init__(self) -> None:
        if self.strain_exponent < 1 or self.rotation_exponent < 1:
            raise ValueError("failure exponents must be at least 1 (convex criterion)")

    def with_scatter(
        self, n_beams: int, modulus: float | None, *, rng: np.random.Generator
    ) -> FailureCriterion:
        """Return the criterion with per-beam thresholds scaled by Weibull factors."""
        if modulus is None:
            return self
        factors = weibull_factors(n_beams, modulus, rng=rng)
        return FailureCriterion(
            self.critical_strain * factors,
            self.critical_rotation * factors,
            self.strain_exponent,
            self.rotation_exponent,
        )

    def scaled(self, factor: float) -> FailureCriterion:
        """Return the criterion with both thresholds multiplied by `factor`."""
        if factor == 1.0:
            return self
        return FailureCriterion(
            self.critical_strain * factor,
            self.critical_rotation * factor,
            self.strain_exponent,
            self.rotation_exponent,
        )

    def terms(self, strain, rotation, beams) -> tuple[np.ndarray, np.ndarray]:
        """Return the strain term ``(<eps>+/eps_cr)^p`` and the rotation term
        ``(|dtheta|/theta_cr)^q`` of the failure index of `beams` (their strains and
        rotations given)."""
        sub = self.subset(np.asarray(beams))
        strain, rotation = np.asarray(strain, dtype=float), np.asarray(rotation, dtype=float)
        tension = (np.maximum(strain, 0.0) / sub.critical_strain) ** sub.strain_exponent
        bending = (np.abs(rotation) / sub.critical_rotation) ** sub.rotation_exponent
        return tension, bending

    def subset(self, beams: np.ndarray) -> FailureCriterion:
        """Return the criterion restricted to `beams` (per-beam thresholds are indexed)."""

        def pick(value):
            return value[beams] if np.ndim(value) else value

        return FailureCriterion(
            pick(self.critical_strain),
            pick(self.critical_rotation),
            self.strain_exponent,
            self.rotation_exponent,
        )

    def index(self, strain, rotation) -> np.ndarray:
        """Return the failure index ``P`` of beams with mechanical `strain` and `rotation`.

        A beam breaks at ``P >= 1``; compression (negative strain) does not count:

        >>> criterion = FailureCriterion(critical_strain=1e-4, critical_rotation=2e-3)
        >>> criterion.index(np.array([1e-4, 5e-5, -1e-3]), np.array([0.0, 1e-3, 0.0]))
        array([1.  , 0.75, 0.  ])
        """
        tension = np.maximum(strain, 0.0)
        tension /= self.critical_strain
        bending = np.abs(rotation)
        bending /= self.critical_rotation
        if self.strain_exponent == 2.0:
            tension *= tension
        elif self.strain_exponent != 1.0:
            tension **= self.strain_exponent
        if self.rotation_exponent != 1.0:
            bending **= self.rotation_exponent
        tension += bending
        return tension

    def first_crossing(
        self,
        strain: tuple[np.ndarray, np.ndarray],
        rotation: tuple[np.ndarray, np.ndarray],
        start: float,
        stop: float,
        *,
        candidates: np.ndarray | None = None,
        relative_tolerance: float = 1e-13,
    ) -> tuple[float, int] | None:
        """Return ``(load, beam)`` of the first beam reaching ``P = 1`` in ``(start, stop]``.

        `strain` and `rotation` are pairs ``(value at load 0, rate)`` of arrays over the
        beams (affine in the load); every beam must have ``P < 1`` at `start`.
        `candidates` restricts the search to some beams (indices into the arrays). Returns
        None when no beam reaches 1 before `stop`.
        """
        beams = np.arange(len(strain[0])) if candidates is None else np.asarray(candidates)
        criterion = self.subset(beams) if candidates is not None else self
        e0, e1 = strain[0][beams], strain[1][beams]
        r0, r1 = rotation[0][beams], rotation[1][beams]

        def index_at(load, keep=slice(None)):
            sub = criterion if isinstance(keep, slice) else criterion.subset(keep)
            return sub.index(e0[keep] + load * e1[keep], r0[keep] + load * r1[keep])

        at_stop = index_at(stop)
        live = np.flatnonzero(at_stop >= 1.0)
        if live.size == 0:
            return None
        low, high = start, stop
        tolerance = relative_tolerance * max(abs(start), abs(stop), 1e-300)
        while high - low > tolerance:
            middle = 0.5 * (low + high)
            if middle in (low, high):
                break
            values = index_at(middle, live)
            crossed = values >= 1.0
            if crossed.any():
                high = middle
                live = live[crossed]
            else:
                low = middle
        final = index_at(high, live)
        winner = live[int(np.argmax(final))]
        return high, int(beams[winner])
