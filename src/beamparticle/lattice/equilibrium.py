"""The linear system of one state of the lattice, kept factorised as the state changes.

For a fixed set of intact beams and contact states, equilibrium on the free DOFs reads
``(A + U V^T) x = r``: ``A`` is the symmetric positive definite stiffness of the active
springs (beam modes, plate ties, closed contacts, sticking contacts), kept as a
factorisation that is updated or downdated by a few columns whenever a spring switches
on or off (:mod:`beamparticle.lattice.backends`); ``U V^T`` is the non-symmetric
coupling of the slipping contacts (a Coulomb force ``mu N`` that follows the normal
force), one column per slipping point, applied by the Woodbury identity over ``A``:

    x = y - Z (I + V^T Z)^-1 V^T y,   y = A^-1 r,   Z = A^-1 U.

``Z`` is kept up to date cheaply: a change ``A' = A + C S C^T`` (S the signs) gives
``Z' = Z - A'^-1 C S C^T Z``, so each solve also solves for the few columns of ``C``
changed since the last one, rather than for all of ``U``; a new slipping point costs
one more column. When the new right-hand side differs from the last one by ``C w`` (a
break or a contact switch at a fixed load: the force of the springs that switched), its
solution follows from the same ``W = A'^-1 C``:

    A'^-1 r = y_last - W S C^T y_last + W w,

so a change while points slip costs one solve of the columns of ``C`` alone.
"""

from __future__ import annotations

import logging

import numpy as np
import scipy.linalg as la
import scipy.linalg.blas as blas
import scipy.sparse as sp

from beamparticle.lattice.backends import Backend, SingularMatrixError

__all__ = ["EquilibriumSystem"]

logger = logging.getLogger(__name__)

_MAX_CHAIN = 20  # incremental solutions in a row (see EquilibriumSystem._increment)


class EquilibriumSystem:
    """Factorised ``A + U V^T`` on the free DOFs, with low-rank changes of ``A``.

    Parameters
    ----------
    matrix : scipy.sparse.spmatrix
        ``A`` on the free DOFs (symmetric positive definite, sparse).
    backend : Backend
        Factorisation backend.
    assemble : callable, optional
        Callable returning the current ``A`` on the free DOFs, used to refactorise after
        `refactor_after` modified columns (a fresh factor bounds round-off growth).
    """

    def __init__(
        self, matrix: sp.spmatrix, backend: Backend, *, assemble=None, refactor_after: int = 6000
    ):
        self.backend = backend
        self.assemble = assemble
        self.refactor_after = refactor_after
        self.n = matrix.shape[0]
        self.factor = backend.factorize(sp.csc_matrix(matrix))
        self.modified_columns = 0
        self.n_factorizations = 1
        self.n_solves = 0
        # slipping contacts: one key and one (u, v) column pair each; Z = A^-1 U
        self._keys: list = []
        self._slip_u = sp.csc_matrix((self.n, 0))
        self._slip_v = sp.csc_matrix((self.n, 0))
        self._v_rows, self._v_local = np.zeros(0, dtype=np.int64), np.zeros((0, 0))
        self._slip_z = np.zeros((self.n, 0), order="F")
        self._z_valid = np.zeros(0, dtype=bool)
        self._pending = []  # (columns, sign) changes of A since Z was last valid
        self._capacitance = None
        self._last = None  # (rhs, A^-1 rhs, chain length) of the last solve

    def modify(self, columns: sp.spmatrix, sign: float, *, definite: bool = False) -> None:
        """Add (sign +1) or remove (-1) ``columns columns^T`` to ``A``.

        `definite`: the caller knows a removal leaves ``A`` positive definite (no check).
        """
        if columns.shape[1] == 0:
            return
        self.modified_columns += columns.shape[1]
        if self.assemble is not None and self.modified_columns > self.refactor_after:
            self.refactorize()
            return
        columns = columns if sp.isspmatrix_csc(columns) else sp.csc_matrix(columns)
        self.factor.modify(columns, sign, definite=definite)
        if self._z_valid.any():
            self._pending.append((columns, float(sign)))
        self._capacitance = None

    def refactorize(self) -> None:
        """Factorise the current ``A`` afresh (from `assemble`)."""
        self.factor = self.backend.factorize(sp.csc_matrix(self.assemble()))
        self.modified_columns = 0
        self.n_factorizations += 1
        self._z_valid[:] = False
        self._pending = []
        self._capacitance = None
        self._last = None

    def set_slip(self, keys, u_columns: sp.spmatrix, v_columns: sp.spmatrix) -> None:
        """Set the non-symmetric term ``U V^T``: one (u, v) column pair per key.

        A key identifies its u column (equal keys, equal columns): columns of keys already
        present keep their ``A^-1 u``.
        """
        old = {key: k for k, key in enumerate(self._keys)}
        keep = [(k, old[key]) for k, key in enumerate(keys) if key in old]
        z = np.zeros((self.n, len(keys)), order="F")  # updated in place by BLAS
        valid = np.zeros(len(keys), dtype=bool)
        if keep:
            new_index, old_index = (np.array(index) for index in zip(*keep, strict=True))
            valid[new_index] = self._z_valid[old_index]
            z[:, new_index] = self._slip_z[:, old_index]
        self._keys = list(keys)
        self._slip_u, self._slip_v = sp.csc_matrix(u_columns), sp.csc_matrix(v_columns)
        # V is local (the slipping points' cells): V^T Z needs the rows of Z there only
        self._v_rows = np.unique(self._slip_v.indices)
        self._v_local = _local_rows(self._slip_v, self._v_rows)
        self._slip_z, self._z_valid = z, valid
        if not valid.any():
            self._pending = []
        self._capacitance = None

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """Return the solution of ``(A + U V^T) x = rhs`` (vector or columns)."""
        rhs = np.asarray(rhs, dtype=float)
        block = rhs.reshape(self.n, -1)
        n_rhs = block.shape[1]
        pending = sp.hstack([c for c, _ in self._pending], format="csc") if self._pending else None
        if pending is not None and np.count_nonzero(self._z_valid) <= pending.shape[1]:
            # fewer slip columns than changed columns: solve the slip columns afresh
            self._z_valid[:] = False
            self._pending, pending = [], None
        signs = None
        if pending is not None:
            signs = np.concatenate([np.full(c.shape[1], s) for c, s in self._pending])
        increment = self._increment(block, pending)
        # with an increment, A'^-1 rhs follows from A'^-1 C, solved for Z anyway; a zero
        # right-hand side (the base load of a stage that starts unloaded) needs no solve
        nonzero = np.flatnonzero(np.any(block != 0.0, axis=0)) if increment is None else []
        columns = [] if increment is not None else [block[:, nonzero]]
        stale = np.flatnonzero(~self._z_valid)
        if pending is not None:
            columns.append(pending.toarray())
        if stale.size:
            columns.append(self._slip_u[:, stale].toarray())
        width = sum(c.shape[1] for c in columns)
        stacked = np.empty((self.n, width), order="F")
        offset = 0
        for column in columns:  # CHOLMOD takes the columns contiguous
            stacked[:, offset : offset + column.shape[1]] = column
            offset += column.shape[1]
        if width:
            solution = np.asarray(self.factor.solve(stacked)).reshape(self.n, -1)
            self.n_solves += 1
        else:
            solution = np.zeros((self.n, 0))
        if increment is None:
            y = np.zeros((self.n, n_rhs), order="F")
            y[:, nonzero] = solution[:, : len(nonzero)]
            offset = len(nonzero)
        else:
            # r = r_last + C w:  A'^-1 r = y_last - W S C^T y_last + W w,  W = A'^-1 C
            y_last = self._last[1]
            solved = solution[:, : pending.shape[1]]
            coefficients = increment - signs[:, None] * _local_transpose_product(pending, y_last)
            y, offset = y_last + solved @ coefficients, 0
        chain = self._last[2] + 1 if increment is not None else 0
        self._last = (block.copy(), y.copy(), chain)
        if pending is not None:
            # Z' = Z - A'^-1 C S C^T Z for the columns that were valid
            width = pending.shape[1]
            solved = solution[:, offset : offset + width]
            if self._z_valid.all():
                coefficients = signs[:, None] * _local_transpose_product(pending, self._slip_z)
                self._slip_z = blas.dgemm(
                    -1.0, solved, coefficients, 1.0, self._slip_z, overwrite_c=True
                )
            else:
                valid = np.flatnonzero(self._z_valid)
                self._slip_z[:, valid] -= solved @ (
                    signs[:, None] * _local_transpose_product(pending, self._slip_z[:, valid])
                )
            offset += width
            self._pending = []
        if stale.size:
            self._slip_z[:, stale] = solution[:, offset : offset + stale.size]
            self._z_valid[stale] = True
        x = y
        if self._keys:
            if self._capacitance is None:
                capacitance = (
                    np.eye(len(self._keys)) + self._v_local.T @ self._slip_z[self._v_rows]
                )
                lu, piv = la.lu_factor(capacitance)
                pivots = np.abs(np.diag(lu))
                if pivots.min() <= 1e-12 * max(pivots.max(), 1.0):
                    raise SingularMatrixError("slipping contacts make the system singular")
                self._capacitance = (lu, piv)
            correction = la.lu_solve(self._capacitance, self._v_local.T @ y[self._v_rows])
            x = blas.dgemm(-1.0, self._slip_z, correction, 1.0, np.asfortranarray(y))
        if not np.all(np.isfinite(x)):
            raise SingularMatrixError("solution is not finite (a free mechanism)")
        return x.reshape(rhs.shape)

    def _increment(self, rhs: np.ndarray, pending: sp.csc_matrix | None) -> np.ndarray | None:
        """Coefficients ``w`` with ``rhs = r_last + C w`` (C the columns changed since the
        last solve), or None when the right-hand sides are not such an increment.

        A break or a contact switch at a fixed load changes the right-hand sides by the
        forces of the springs that switched, combinations of their columns: ``A'^-1 C``
        is then all the new solve needs (up to `_MAX_CHAIN` times in a row, then the
        right-hand sides are solved themselves, against round-off growth).
        """
        if pending is None or self._last is None:
            return None
        last_rhs, _, chain = self._last
        if chain >= _MAX_CHAIN or last_rhs.shape != rhs.shape:
            return None
        delta = rhs - last_rhs
        support = np.unique(pending.indices)
        if np.count_nonzero(delta) != np.count_nonzero(delta[support]):
            return None  # the right-hand sides changed outside the changed columns
        local = _local_rows(pending, support)
        w = np.linalg.lstsq(local, delta[support], rcond=None)[0]
        scale = np.abs(rhs[support]).max(initial=0.0) + np.abs(last_rhs[support]).max(initial=0.0)
        if np.abs(local @ w - delta[support]).max(initial=0.0) > 1e-13 * scale:
            return None
        return w


def _local_transpose_product(columns: sp.csc_matrix, dense: np.ndarray) -> np.ndarray:
    """``columns^T dense`` from the entries of the few sparse columns (no copy of dense)."""
    column = np.repeat(np.arange(columns.shape[1]), np.diff(columns.indptr))
    out = np.zeros((columns.shape[1], dense.shape[1]))
    np.add.at(out, column, columns.data[:, None] * dense[columns.indices])
    return out


def _local_rows(columns: sp.csc_matrix, rows: np.ndarray) -> np.ndarray:
    """The dense block ``columns[rows]`` for sorted unique `rows` holding every entry."""
    block = np.zeros((len(rows), columns.shape[1]))
    column = np.repeat(np.arange(columns.shape[1]), np.diff(columns.indptr))
    np.add.at(block, (np.searchsorted(rows, columns.indices), column), columns.data)
    return block
