"""Linear static solution with prescribed DOFs: ``K u = f`` with ``u[dofs] = values``.

The free block ``K_ff`` is factorised once by a backend of
:mod:`beamparticle.lattice.backends`; each solve then costs one forward/back
substitution: ``K_ff u_f = f_f - K_fp u_p``, and the reactions are ``K u - f`` at the
prescribed DOFs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from beamparticle.lattice.backends import Backend, Factorization, get_backend

__all__ = ["Constraints", "ConstrainedSystem", "StaticSolution", "solve_static"]


@dataclass(frozen=True)
class Constraints:
    """Prescribed DOFs and their values (m or rad)."""

    dofs: np.ndarray
    values: np.ndarray

    def __post_init__(self) -> None:
        dofs = np.asarray(self.dofs, dtype=np.int64)
        values = np.broadcast_to(np.asarray(self.values, dtype=float), dofs.shape).copy()
        if len(np.unique(dofs)) != len(dofs):
            raise ValueError("a DOF is prescribed twice")
        object.__setattr__(self, "dofs", dofs)
        object.__setattr__(self, "values", values)

    @classmethod
    def combine(cls, *parts: Constraints) -> Constraints:
        """Return the union of several sets of prescribed DOFs."""
        return cls(
            np.concatenate([p.dofs for p in parts]), np.concatenate([p.values for p in parts])
        )

    def scaled(self, factor: float) -> Constraints:
        """Return the same DOFs with values multiplied by `factor`."""
        return Constraints(self.dofs, self.values * factor)


@dataclass(frozen=True)
class StaticSolution:
    """Displacements (3 n,) and reactions (3 n,, zero at free DOFs) of a static solve."""

    displacement: np.ndarray
    reaction: np.ndarray


class ConstrainedSystem:
    """A stiffness matrix with a fixed set of prescribed DOFs, factorised once.

    Parameters
    ----------
    stiffness : scipy.sparse.spmatrix
        (N, N) symmetric positive semi-definite stiffness matrix.
    prescribed : ndarray
        Indices of the prescribed DOFs (their values are given at each solve).
    backend : Backend or str, optional
        Factorisation backend or its name (``"auto"``, ``"cholmod"``, ``"superlu"``).
    """

    def __init__(
        self, stiffness: sp.spmatrix, prescribed: np.ndarray, *, backend: Backend | str = "auto"
    ):
        self.stiffness = sp.csc_matrix(stiffness)
        n = self.stiffness.shape[0]
        self.prescribed = np.asarray(prescribed, dtype=np.int64)
        free = np.ones(n, dtype=bool)
        free[self.prescribed] = False
        self.free = np.flatnonzero(free)
        self.backend = get_backend(backend) if isinstance(backend, str) else backend
        self._coupling = self.stiffness[self.free][:, self.prescribed]
        self.factor: Factorization = self.backend.factorize(
            self.stiffness[self.free][:, self.free]
        )

    @property
    def n_dofs(self) -> int:
        return self.stiffness.shape[0]

    def solve(self, forces: np.ndarray, values: np.ndarray) -> StaticSolution:
        """Return the solution for nodal `forces` (N) and prescribed `values`."""
        forces = np.asarray(forces, dtype=float)
        displacement = np.zeros(self.n_dofs)
        displacement[self.prescribed] = values
        rhs = forces[self.free] - self._coupling @ displacement[self.prescribed]
        displacement[self.free] = self.factor.solve(rhs)
        reaction = np.zeros(self.n_dofs)
        reaction[self.prescribed] = (
            self.stiffness[self.prescribed] @ displacement - forces[self.prescribed]
        )
        return StaticSolution(displacement, reaction)


def solve_static(
    stiffness: sp.spmatrix,
    forces: np.ndarray,
    constraints: Constraints,
    *,
    backend: Backend | str = "auto",
) -> StaticSolution:
    """Return the displacements and reactions of ``K u = f`` with `constraints`."""
    system = ConstrainedSystem(stiffness, constraints.dofs, backend=backend)
    return system.solve(forces, constraints.values)
