"""The factorised equilibrium system with slip coupling, against dense direct solutions.

The incremental right-hand side (a change ``r = r_last + C w`` solved through
``A'^-1 C`` alone) and the plain path must both give ``(A + U V^T)^-1 r``.
"""

import numpy as np
import pytest
import scipy.sparse as sp

from beamparticle.lattice.backends import available_backends, get_backend
from beamparticle.lattice.equilibrium import _MAX_CHAIN, EquilibriumSystem

N = 60


def _spd(rng):
    A = sp.random(N, N, density=0.08, random_state=np.random.RandomState(3))
    return sp.csc_matrix(A @ A.T + sp.eye(N) * 4.0)


def _local_columns(rng, width=3):
    """Columns supported on a few DOFs, like a beam's modes on its two cells."""
    rows = rng.choice(N, size=6, replace=False)
    return sp.csc_matrix(
        (rng.normal(size=6 * width) * 0.4, (np.tile(rows, width), np.repeat(np.arange(width), 6))),
        shape=(N, width),
    )


def _direct(A, U, V, r):
    return np.linalg.solve(A + U @ V.T, r)


@pytest.mark.parametrize("name", available_backends())
def test_downdates_with_increments_match_direct_solutions_with_slip(name):
    rng = np.random.default_rng(7)
    A0 = _spd(rng)
    system = EquilibriumSystem(A0, get_backend(name))
    k = 5  # slip columns: more than the 3 changed columns of a break
    U = np.zeros((N, k))
    V = np.zeros((N, k))
    for j in range(k):
        rows = rng.choice(N, size=4, replace=False)
        U[rows, j] = rng.normal(size=4) * 0.3
        V[rows, j] = rng.normal(size=4) * 0.3
    system.set_slip(list(range(k)), sp.csc_matrix(U), sp.csc_matrix(V))
    A = A0.toarray()
    r = rng.normal(size=(N, 1))
    np.testing.assert_allclose(system.solve(r), _direct(A, U, V, r), rtol=1e-10)
    increments = 0
    for _ in range(2 * _MAX_CHAIN + 3):
        C = _local_columns(rng)
        sign = 1.0 if rng.random() < 0.5 else -1.0
        if sign < 0:
            C = C * 0.3  # small removals keep A positive definite
        system.modify(C, sign)
        A = A + sign * (C @ C.T).toarray()
        # the right-hand side changes by a combination of the changed columns
        r = r + C @ rng.normal(size=(3, 1))
        before = system._last
        x = system.solve(r)
        increments += before is not None and system._last[2] > 0
        np.testing.assert_allclose(x, _direct(A, U, V, r), rtol=1e-8, atol=1e-12)
    assert increments > _MAX_CHAIN  # the incremental path was taken, chains were cut


@pytest.mark.parametrize("name", available_backends())
def test_a_change_outside_the_columns_is_solved_directly(name):
    rng = np.random.default_rng(8)
    A0 = _spd(rng)
    system = EquilibriumSystem(A0, get_backend(name))
    U = np.zeros((N, 4))
    V = np.zeros((N, 4))
    U[[1, 2, 3, 4], range(4)] = 0.2
    V[[5, 6, 7, 8], range(4)] = 0.3
    system.set_slip(list(range(4)), sp.csc_matrix(U), sp.csc_matrix(V))
    A = A0.toarray()
    r = rng.normal(size=(N, 1))
    system.solve(r)
    C = _local_columns(rng)
    system.modify(C, 1.0)
    A = A + (C @ C.T).toarray()
    r = r + rng.normal(size=(N, 1)) * 1e-3  # not a combination of C
    np.testing.assert_allclose(system.solve(r), _direct(A, U, V, r), rtol=1e-9)
    assert system._last[2] == 0
