"""Sparse linear algebra of the exact solve: pattern-reusing assembly, the quasi-definite KKT system, projections."""

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

# Smallest regularisation factorised by a projection step; smaller ones are reached by iterative refinement.
_STABLE_DAMPING = 1e-10


_REFINEMENTS = 3


class _Assembler:
    """Sparse matrices whose pattern stays the same from call to call, assembled from (rows, cols, vals).

    The pattern of every key is sorted and its duplicates found once; later
    calls only sum the values into place (``np.bincount``), which costs far
    less than a COO to CSR conversion per call.
    """

    def __init__(self):
        self._patterns = {}

    def __call__(self, key, rows, cols, vals, shape):
        """The csr matrix ``shape`` with ``vals`` summed at (rows, cols)."""
        pattern = self._patterns.get(key)
        if pattern is None or pattern[0] != len(vals):
            linear = np.asarray(rows, dtype=np.int64) * shape[1] + np.asarray(cols, dtype=np.int64)
            unique, inverse = np.unique(linear, return_inverse=True)
            row_of, col_of = np.divmod(unique, shape[1])
            indptr = np.searchsorted(row_of, np.arange(shape[0] + 1))
            pattern = (len(vals), inverse.ravel(), col_of, indptr)
            self._patterns[key] = pattern
        _, inverse, indices, indptr = pattern
        data = np.bincount(inverse, weights=vals, minlength=len(indices))
        return sp.csr_matrix((data, indices, indptr), shape=shape)


def _factor(matrix):
    """Sparse LU of a structurally symmetric matrix (minimum degree on A^T + A, diagonal pivots)."""
    return splu(matrix, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options={"SymmetricMode": True})


def saddle_matrix(H, A, delta):
    """The csc matrix ``[[H, A^T], [A, -delta I]]`` of (n, n) ``H`` and (m, n) ``A``, assembled in one pass."""
    H, A = H.tocoo(), A.tocoo()
    n, m = H.shape[0], A.shape[0]
    diagonal = np.arange(n, n + m)
    rows = np.concatenate([H.row, A.col, A.row + n, diagonal])
    cols = np.concatenate([H.col, A.row + n, A.col, diagonal])
    vals = np.concatenate([H.data, A.data, A.data, np.full(m, -delta)])
    return sp.csc_matrix((vals, (rows, cols)), shape=(n + m, n + m))


def factor_saddle(H, A, delta, target=None):
    """LU of :func:`saddle_matrix`, raising ``delta`` a thousandfold while the factorisation is singular.

    Parameters
    ----------
    H, A : sparse matrices
    delta : float
        Regularisation of the factorised matrix.
    target : float, optional
        Solve for the matrix with this (smaller) regularisation instead,
        by iterative refinement on the factorisation with ``delta``: the
        diagonal-pivot LU of a quasi-definite matrix is stable only while
        its regularisation is not too small.

    Returns
    -------
    callable
        ``solve(top, bottom)``: the (n,) upper part of the solution for the
        right-hand side ``[top, bottom]``.
    """
    n = H.shape[0]
    delta = max(delta, 1e-300)
    while True:
        try:
            lu = _factor(saddle_matrix(H, A, delta))
            break
        except RuntimeError:
            if delta > 1e-3:
                raise
            delta *= 1e3
    if target is None or target >= delta:
        return lambda top, bottom: lu.solve(np.concatenate([top, bottom]))[:n]
    exact = saddle_matrix(H, A, target).tocsr()

    def solve(top, bottom):
        rhs = np.concatenate([top, bottom])
        z = lu.solve(rhs)
        for _ in range(_REFINEMENTS):
            z += lu.solve(rhs - exact @ z)
        return z[:n]

    return solve


def kkt_step(J, r, A, c, mu, delta):
    """The SQP step of min |r + J dx|^2 / 2 + mu |dx|^2 / 2 subject to A dx = -c.

    Returns
    -------
    dx : (3n,) float
    predicted : float
        The model's change of the objective, ``g . dx + dx . J^T J dx / 2``.
    correct : callable
        ``correct(c_new)``: the step (3n,) of least ``dx . (J^T J + mu I) dx``
        with ``A dx = -c_new``, from the same factorisation (a second-order
        correction back onto the constraints).
    """
    n = J.shape[1]
    gradient = J.T @ r
    H = (J.T @ J + mu * sp.identity(n)).tocoo()
    solve = factor_saddle(H, A, delta)
    dx = solve(-gradient, -c)
    Jdx = J @ dx
    zeros = np.zeros(n)
    return dx, float(gradient @ dx + 0.5 * Jdx @ Jdx), lambda c_new: solve(zeros, -c_new)


def projection_step(A, c, damping, refine=False):
    """The minimum-norm Gauss-Newton step ``-A^T (A A^T + damping I)^-1 c`` onto the linearised constraints, (3n,).

    Solved as the augmented system ``[[I, A^T], [A, -damping I]]`` rather than
    through ``A A^T``, whose condition number is the square of ``A``'s: near
    dependent constraints keep the step accurate to round-off.  With
    ``refine`` the system is factorised with a damping of at least
    ``_STABLE_DAMPING`` and solved for ``damping`` by iterative refinement.
    """
    n = A.shape[1]
    if not refine:
        return factor_saddle(sp.identity(n), A, damping)(np.zeros(n), -c)
    return factor_saddle(sp.identity(n), A, max(damping, _STABLE_DAMPING), target=damping)(np.zeros(n), -c)
