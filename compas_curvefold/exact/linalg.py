"""Sparse linear algebra of the exact solve: pattern-reusing assembly, the quasi-definite KKT system, projections.

The saddle matrices ``[[H, A^T], [A, -delta I]]`` of the solve are symmetric
quasi-definite (``H`` positive definite, ``delta > 0``), so they have an
LDL^T factorisation in any symmetric order.  A :class:`Factoriser` keeps, per
kind of system, the sparsity pattern and the symbolic analysis (ordering,
elimination tree) of its last factorisation and only refactorises the values
while the pattern stays inside it: ``"qdldl"`` (the default, through the
``qdldl`` package) or ``"superlu"`` (a full sparse LU every call, the
fallback when ``qdldl`` does not import).  The solves run with BLAS held to
one thread (:func:`one_blas_thread`).
"""

from functools import wraps

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu
from threadpoolctl import threadpool_limits

try:
    import qdldl
except ImportError:  # the SuperLU fallback
    qdldl = None

# Smallest regularisation factorised by a projection step; smaller ones are reached by iterative refinement.
_STABLE_DAMPING = 1e-10


_REFINEMENTS = 3


METHODS = ("qdldl", "superlu")
"""The factorisations a :class:`Factoriser` can use."""


def one_blas_thread(function):
    """``function`` run with the BLAS libraries' thread pools limited to one thread (threadpoolctl).

    The solve's dense work comes in small pieces (per-quad 4 x 3 blocks, the
    supernodes of thin strip meshes), too small to share out: a second
    OpenBLAS thread only spins between the calls.  On the 2-core machine a
    warm update of 774 vertices takes the same wall time on one thread at
    half the CPU (so it keeps its pace when the other core is busy), and a
    cold solve of 12k vertices is faster on one.  The previous limits are
    restored on return.  The limit is the process's, and a thread other than
    the main one cannot change it once the main thread has set one: a server
    that solves in request threads holds it in its main thread instead
    (:func:`~compas_curvefold.grasshopper.hops.server.serve_until_stopped`).
    """

    @wraps(function)
    def limited(*args, **kwargs):
        with threadpool_limits(limits=1, user_api="blas"):
            return function(*args, **kwargs)

    return limited


class _Assembler:
    """Sparse matrices whose pattern stays the same from call to call, assembled from (rows, cols) and values.

    The pattern of every key is sorted and its duplicates found once; later
    calls only sum the values into place (``np.bincount``), which costs far
    less than a COO to CSR conversion per call.
    """

    def __init__(self):
        self._patterns = {}

    def __call__(self, key, index, vals, shape):
        """The csr matrix ``shape`` with ``vals`` summed at (rows, cols) = ``index()``.

        ``index`` is called only where the pattern of ``key`` is built (the
        first call, or one with another number of values).
        """
        pattern = self._patterns.get(key)
        if pattern is None or pattern[0] != len(vals):
            rows, cols = index()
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


def _symmetric(upper):
    """The full csc matrix of a symmetric matrix given by its upper triangle (explicit zeros kept)."""
    upper = upper.tocoo()
    off = upper.row != upper.col
    rows = np.concatenate([upper.row, upper.col[off]])
    cols = np.concatenate([upper.col, upper.row[off]])
    return sp.csc_matrix((np.concatenate([upper.data, upper.data[off]]), (rows, cols)), shape=upper.shape)


def _canonical(matrix):
    """``matrix`` as csr with sorted column indices and no duplicates."""
    matrix = matrix.tocsr()
    matrix.sum_duplicates()
    return matrix


def saddle_upper(H, A, delta):
    """The upper triangle of :func:`saddle_matrix` as a canonical csc matrix, assembled without a COO pass.

    Parameters
    ----------
    H : (n, n) sparse matrix
        Symmetric.
    A : (m, n) sparse matrix
    delta : float
        Regularisation of the constraint block.

    Returns
    -------
    (n + m, n + m) csc_matrix
        Column ``j < n`` holds ``H``'s entries of rows ``<= j``, column ``n + i``
        row ``i`` of ``A`` and ``-delta`` on the diagonal.
    """
    H, A = _canonical(H), _canonical(A)
    n, m = H.shape[0], A.shape[0]
    column = np.repeat(np.arange(n), np.diff(H.indptr))
    upper = H.indices <= column
    counts = np.concatenate([np.bincount(column[upper], minlength=n), np.diff(A.indptr) + 1])
    indptr = np.concatenate([[0], np.cumsum(counts)])
    ends = A.indptr[1:]
    indices = np.concatenate([H.indices[upper], np.insert(A.indices, ends, n + np.arange(m))])
    data = np.concatenate([H.data[upper], np.insert(A.data, ends, -delta)])
    return sp.csc_matrix((data, indices, indptr), shape=(n + m, n + m))


def saddle_matrix(H, A, delta):
    """The csc matrix ``[[H, A^T], [A, -delta I]]`` of (n, n) ``H`` and (m, n) ``A``, assembled in one pass."""
    H, A = H.tocoo(), A.tocoo()
    n, m = H.shape[0], A.shape[0]
    diagonal = np.arange(n, n + m)
    rows = np.concatenate([H.row, A.col, A.row + n, diagonal])
    cols = np.concatenate([H.col, A.row + n, A.col, diagonal])
    vals = np.concatenate([H.data, A.data, A.data, np.full(m, -delta)])
    return sp.csc_matrix((vals, (rows, cols)), shape=(n + m, n + m))


class _Pattern:
    """A sparsity pattern (canonical upper-triangular csc) and the qdldl factorisation built on it."""

    def __init__(self, upper):
        self.indptr, self.indices = upper.indptr, upper.indices
        self.shape = upper.shape
        self.keys = self._keys(upper)
        self.solver = qdldl.Solver(upper, upper=True)

    @staticmethod
    def _keys(upper):
        """Column-major linear index of every stored entry, (nnz,) int64, ascending."""
        column = np.repeat(np.arange(upper.shape[1], dtype=np.int64), np.diff(upper.indptr))
        return column * upper.shape[0] + upper.indices

    def values(self, upper):
        """``upper``'s values on this pattern (zeros where it has no entry), or None when it does not fit."""
        if upper.shape != self.shape:
            return None
        if np.array_equal(upper.indptr, self.indptr) and np.array_equal(upper.indices, self.indices):
            return upper.data
        keys = self._keys(upper)
        at = np.minimum(np.searchsorted(self.keys, keys), len(self.keys) - 1)
        if not np.array_equal(self.keys[at], keys):
            return None
        data = np.zeros(len(self.keys))
        data[at] = upper.data
        return data

    def union(self, upper):
        """The csc matrix of ``upper``'s values on the union of its pattern and this one."""
        keys = self._keys(upper)
        union = np.union1d(self.keys, keys)
        data = np.zeros(len(union))
        data[np.searchsorted(union, keys)] = upper.data
        column, row = np.divmod(union, self.shape[0])
        indptr = np.searchsorted(column, np.arange(self.shape[1] + 1))
        return sp.csc_matrix((data, row, indptr), shape=self.shape)


class Factoriser:
    """Factorisations of saddle matrices that reuse the symbolic analysis of every kind of system.

    Parameters
    ----------
    method : str
        ``"qdldl"`` (LDL^T; the symbolic analysis is kept per ``kind`` and
        redone only when a matrix has an entry outside its pattern, which
        then grows to the union) or ``"superlu"`` (a sparse LU from scratch
        every call).  ``"qdldl"`` falls back to ``"superlu"`` when the
        ``qdldl`` package does not import.

    Attributes
    ----------
    analyses : int
        Symbolic analyses done so far (qdldl).
    factorisations : int
        Numeric factorisations done so far.
    """

    def __init__(self, method="qdldl"):
        if method not in METHODS:
            raise ValueError(f"unknown factorisation {method!r}; give one of {', '.join(METHODS)}")
        self.method = method if qdldl is not None else "superlu"
        self._patterns = {}
        self.analyses = 0
        self.factorisations = 0

    def __call__(self, kind, H, A, delta):
        """Factorise :func:`saddle_matrix` ``(H, A, delta)``; returns ``solve(rhs)`` of the full system.

        Raises RuntimeError when the matrix is singular to working precision
        (a zero pivot).
        """
        return self.factor(kind, saddle_upper(H, A, delta))

    def factor(self, kind, upper):
        """Factorise the symmetric matrix whose upper triangle is ``upper`` (canonical csc, :func:`saddle_upper`).

        Returns ``solve(rhs)``; raises RuntimeError where a fresh
        factorisation meets a zero pivot.  qdldl's refactorisation on a kept
        analysis does not report one: its solve is then wrong, which the
        solve's callers catch, as they accept no step that the constraints
        and the objective evaluated at it do not confirm.
        """
        self.factorisations += 1
        if self.method == "superlu":
            return _factor(_symmetric(upper)).solve
        pattern = self._patterns.get(kind)
        data = None if pattern is None else pattern.values(upper)
        if data is None:
            if pattern is not None and pattern.shape == upper.shape:
                upper = pattern.union(upper)
            self._patterns.pop(kind, None)
            pattern = _Pattern(upper)
            self.analyses += 1
            self._patterns[kind] = pattern
        else:
            pattern.solver.update(
                sp.csc_matrix((data, pattern.indices, pattern.indptr), shape=pattern.shape), upper=True
            )
        return pattern.solver.solve


def factor_saddle(H, A, delta, target=None, factoriser=None, kind="saddle"):
    """Factorisation of :func:`saddle_matrix`, raising ``delta`` a thousandfold while it is singular.

    Parameters
    ----------
    H, A : sparse matrices
    delta : float
        Regularisation of the factorised matrix.
    target : float, optional
        Solve for the matrix with this (smaller) regularisation instead,
        by iterative refinement on the factorisation with ``delta``: the
        diagonal-pivot factorisation of a quasi-definite matrix is stable
        only while its regularisation is not too small.
    factoriser : Factoriser, optional
        Keeps the symbolic analysis between calls (default: a new qdldl one).
    kind : str
        The factoriser's name for this system's pattern.

    Returns
    -------
    callable
        ``solve(top, bottom)``: the (n,) upper part of the solution for the
        right-hand side ``[top, bottom]``.
    """
    n, delta = H.shape[0], max(delta, 1e-300)
    factor, delta = _factor_regularised(saddle_upper(H, A, delta), n, delta, factoriser, kind)
    if target is None or target >= delta:
        return lambda top, bottom: factor(np.concatenate([top, bottom]))[:n]
    exact = saddle_matrix(H, A, target).tocsr()

    def solve(top, bottom):
        rhs = np.concatenate([top, bottom])
        z = factor(rhs)
        for _ in range(_REFINEMENTS):
            z += factor(rhs - exact @ z)
        return z[:n]

    return solve


def _factor_regularised(upper, n, delta, factoriser, kind):
    """``factoriser.factor`` of a :func:`saddle_upper` matrix, its ``-delta`` raised a thousandfold while singular.

    Returns the full system's solve and the regularisation it was
    factorised with.  ``upper``'s constraint diagonal is changed in place.
    """
    factoriser = factoriser or Factoriser()
    diagonal = upper.indptr[n + 1 :] - 1  # the last entry of every constraint column
    while True:
        try:
            return factoriser.factor(kind, upper), delta
        except RuntimeError:
            if delta > 1e-3:
                raise
            delta *= 1e3
            upper.data[diagonal] = -delta


class KKTSystem:
    """The SQP systems at one iterate, min |r + J dx|^2 / 2 + mu |dx|^2 / 2 subject to A dx = -c, for any damping.

    ``J^T J``, the gradient and the saddle matrix are assembled once; a
    step with another damping ``mu`` (a rejected step retried) only
    rewrites the diagonal of ``H = J^T J + mu I`` before it refactorises,
    with the regularisation the iterate's last factorisation needed (qdldl
    reports a zero pivot only where it analyses a pattern afresh).

    Parameters
    ----------
    J : (k, 3n) sparse matrix
        Objective Jacobian.
    r : (k,) float
        Objective residuals.
    A : (m, 3n) sparse matrix
        Constraint Jacobian.
    c : (m,) float
        Constraint residuals.
    delta : float
        Regularisation of the saddle matrix's constraint block; raised a
        thousandfold while the matrix is singular, and kept raised.
    factoriser : Factoriser, optional
        Keeps the symbolic analysis of the system from call to call.
    """

    def __init__(self, J, r, A, c, delta, factoriser=None):
        self.J, self.A, self.c, self.delta = J, A, c, max(delta, 1e-300)
        self.factoriser = factoriser or Factoriser()
        self.gradient = J.T @ r
        self._upper = None

    def step(self, mu):
        """The step at damping ``mu``.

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
        n = self.J.shape[1]
        if self._upper is None:
            # H's pattern is that of J^T J's nonzeros and the diagonal, whatever mu > 0.
            normal = (self.J.T @ self.J).tocsr()
            self._upper = saddle_upper(normal + mu * sp.identity(n, format="csr"), self.A, self.delta)
            self._diagonal = self._upper.indptr[1 : n + 1] - 1  # the last entry of every column of H
            self._normal_diagonal = normal.diagonal()
        else:
            self._upper.data[self._diagonal] = self._normal_diagonal + mu
        factor, self.delta = _factor_regularised(self._upper, n, self.delta, self.factoriser, "kkt")
        zeros = np.zeros(n)

        def solve(top, bottom):
            return factor(np.concatenate([top, bottom]))[:n]

        dx = solve(-self.gradient, -self.c)
        Jdx = self.J @ dx
        return dx, float(self.gradient @ dx + 0.5 * Jdx @ Jdx), lambda c_new: solve(zeros, -c_new)


def kkt_step(J, r, A, c, mu, delta, factoriser=None):
    """The SQP step of min |r + J dx|^2 / 2 + mu |dx|^2 / 2 subject to A dx = -c (:meth:`KKTSystem.step`).

    ``factoriser`` (:class:`Factoriser`, optional) keeps the symbolic
    analysis of the system from call to call.
    """
    return KKTSystem(J, r, A, c, delta, factoriser).step(mu)


def projection_step(A, c, damping, refine=False, factoriser=None):
    """The minimum-norm Gauss-Newton step ``-A^T (A A^T + damping I)^-1 c`` onto the linearised constraints, (3n,).

    Solved as the augmented system ``[[I, A^T], [A, -damping I]]`` rather than
    through ``A A^T``, whose condition number is the square of ``A``'s: near
    dependent constraints keep the step accurate to round-off.  With
    ``refine`` the system is factorised with a damping of at least
    ``_STABLE_DAMPING`` and solved for ``damping`` by iterative refinement.
    ``factoriser`` (:class:`Factoriser`, optional) keeps the symbolic
    analysis of the system from call to call.
    """
    n = A.shape[1]
    if not refine:
        return factor_saddle(sp.identity(n), A, damping, factoriser=factoriser, kind="projection")(np.zeros(n), -c)
    stable = max(damping, _STABLE_DAMPING)
    return factor_saddle(sp.identity(n), A, stable, damping, factoriser, "projection")(np.zeros(n), -c)
