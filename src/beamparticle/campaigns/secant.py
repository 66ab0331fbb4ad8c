"""Broyden's secant method for targets met by scaling parameters, as ask and tell.

The unknowns are the logarithms ``x`` of the factors that scale the adjusted
parameters (1 at the start); the residuals are ``r(x) = log(mean / target)``, one per
target. In these variables a lattice beam's response is nearly linear: scaling the
beam thresholds scales the peak force and its displacement alike, scaling the modulus
scales the force only. The search

1. evaluates the start ``x0 = 0`` and, in the same batch, ``x0 + h e_j`` for each
   unknown (``h = log(1 + difference_step)``): a finite-difference Jacobian;
2. then takes secant steps ``x <- x - J^-1 r`` (each at most a factor 2 on every
   parameter), updating ``J`` by Broyden's rank-one formula after each step,

until every relative error ``|mean / target - 1|`` is within the tolerance or the
steps are spent. A search may instead start from a point ``start`` with the Jacobian
of an earlier search (``jacobian``; e.g. the same calibration on coarser meshes): it
then evaluates the start alone and goes on with secant steps from there.
:attr:`SecantSearch.best` is the evaluation with the smallest largest error. The search
is deterministic: the same answers give the same points, which is what lets a resumed
campaign find the evaluations it has already run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["SearchPoint", "SecantSearch"]

#: the largest change of a parameter in one secant step (a factor)
MAX_STEP_FACTOR = 2.0


@dataclass(frozen=True)
class SearchPoint:
    """A point of the search: the log factors of the adjusted parameters.

    Attributes
    ----------
    evaluation : int
        Its number, from 0, in the order of evaluation.
    kind : str
        ``start``, ``difference`` (a finite-difference point) or ``secant``.
    log_factors : tuple of float
        ``x``, one per target.
    """

    evaluation: int
    kind: str
    log_factors: tuple[float, ...]

    @property
    def factors(self) -> tuple[float, ...]:
        """The factors ``exp(x)`` that scale the parameters."""
        return tuple(math.exp(x) for x in self.log_factors)


@dataclass
class SecantSearch:
    """The state of one search (see the module docstring).

    Attributes
    ----------
    targets : tuple of float
        The target values (positive).
    tolerance : float
        Largest relative error accepted on every target.
    max_steps : int
        Secant steps at most (the start and the differences not counted).
    difference_step : float
        Relative change of each parameter for the finite differences.
    start : tuple of float, optional
        ``x0``, the log factors of the first point (default 0: the base values).
    jacobian : numpy.ndarray, optional
        An estimate of ``dr/dx`` (n, n) to start from instead of finite differences.
    """

    targets: tuple[float, ...]
    tolerance: float
    max_steps: int
    difference_step: float = 0.05
    start: tuple[float, ...] | None = None
    jacobian: np.ndarray | None = None
    evaluated: list[tuple[SearchPoint, tuple[float, ...]]] = field(default_factory=list)
    _jacobian: np.ndarray | None = None
    _last: tuple[np.ndarray, np.ndarray] | None = None
    _asked: list[SearchPoint] = field(default_factory=list)
    _steps: int = 0
    done: bool = False

    def relative_errors(self, means) -> tuple[float, ...]:
        """``mean / target - 1`` for each target."""
        return tuple(m / t - 1.0 for m, t in zip(means, self.targets, strict=True))

    def meets(self, means) -> bool:
        """True if every relative error of `means` is within the tolerance."""
        return all(abs(e) <= self.tolerance for e in self.relative_errors(means))

    def _points(self, kind_and_x) -> list[SearchPoint]:
        """Number the points to ask after those evaluated."""
        first = len(self.evaluated)
        return [
            SearchPoint(first + k, kind, tuple(float(v) for v in x))
            for k, (kind, x) in enumerate(kind_and_x)
        ]

    def ask(self) -> list[SearchPoint]:
        """Return the points to evaluate next (empty when the search is over)."""
        if self.done:
            return []
        n = len(self.targets)
        if not self.evaluated:
            x0 = np.zeros(n) if self.start is None else np.asarray(self.start, dtype=float)
            h = math.log1p(self.difference_step)
            differences = (
                [("difference", x0 + h * np.eye(n)[j]) for j in range(n)]
                if self.jacobian is None
                else []  # the Jacobian is known: the start alone
            )
            self._asked = self._points([("start", x0), *differences])
        else:
            x, r = self._last
            try:
                step = -np.linalg.solve(self._jacobian, r)
            except np.linalg.LinAlgError:
                step = -np.linalg.lstsq(self._jacobian, r, rcond=None)[0]
            size = float(np.abs(step).max())
            if not size > 0:  # no parameter moves the residuals: nothing more to try
                self.done = True
                return []
            step *= min(1.0, math.log(MAX_STEP_FACTOR) / size)
            self._asked = self._points([("secant", x + step)])
        return list(self._asked)

    def tell(self, means: list[tuple[float, ...]]) -> None:
        """Give the mean of each target at each point of the last :meth:`ask`."""
        points, self._asked = self._asked, []
        for point, mean in zip(points, means, strict=True):
            if not all(m > 0 and math.isfinite(m) for m in mean):
                raise ValueError(f"expected positive means, got {mean} at {point}")
            self.evaluated.append((point, tuple(mean)))
        residual = [np.log(np.asarray(m) / np.asarray(self.targets)) for m in means]
        x = [np.asarray(p.log_factors) for p in points]
        if points[0].kind == "start":
            h = math.log1p(self.difference_step)
            if len(points) > 1:
                self._jacobian = np.column_stack([(r - residual[0]) / h for r in residual[1:]])
            else:
                self._jacobian = np.array(self.jacobian, dtype=float)
            self._last = (x[0], residual[0])
            self.done = self.meets(means[0])
        else:
            dx, dr = x[0] - self._last[0], residual[0] - self._last[1]
            self._jacobian = self._jacobian + np.outer(dr - self._jacobian @ dx, dx) / (dx @ dx)
            self._last = (x[0], residual[0])
            self._steps += 1
            self.done = self.meets(means[0]) or self._steps >= self.max_steps
        self.done = self.done or self.meets(self.best_means)

    @property
    def current_jacobian(self) -> np.ndarray | None:
        """The Jacobian estimate after the last answer (Broyden-updated), if any."""
        return None if self._jacobian is None else self._jacobian.copy()

    @property
    def best(self) -> SearchPoint:
        """The evaluated point with the smallest largest relative error."""
        return min(self.evaluated, key=lambda e: max(map(abs, self.relative_errors(e[1]))))[0]

    @property
    def best_means(self) -> tuple[float, ...]:
        """The means at :attr:`best`."""
        best = self.best
        return next(mean for point, mean in self.evaluated if point is best)

    @property
    def converged(self) -> bool:
        """True if the best point meets every target within the tolerance."""
        return bool(self.evaluated) and self.meets(self.best_means)
