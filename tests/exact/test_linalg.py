"""The LDL^T factorisation of the KKT and projection systems against SuperLU, on the solve's own matrices.

The matrices are those of a strip mesh on a cylinder: at its untouched
(folded) positions the constraint Jacobian has full rank; on the flat sheet
(every crease unfolded) it is rank-deficient, and only the ``-delta I``
block of the saddle matrix keeps the pivots of the dependent rows off zero.
"""

import numpy as np
import pytest
import scipy.sparse as sp

from compas_curvefold import pipeline
from compas_curvefold.exact.constraints import Constraints
from compas_curvefold.exact.linalg import Factoriser
from compas_curvefold.exact.linalg import KKTSystem
from compas_curvefold.exact.linalg import factor_saddle
from compas_curvefold.exact.linalg import kkt_step
from compas_curvefold.exact.linalg import projection_step
from compas_curvefold.exact.linalg import saddle_matrix
from compas_curvefold.exact.linalg import saddle_upper
from compas_curvefold.exact.objective import Objective
from compas_curvefold.exact.settings import ExactSettings
from compas_curvefold.geometry import pattern
from compas_curvefold.geometry import surfaces
from compas_curvefold.geometry.curves import CreaseCurve
from compas_curvefold.geometry.curves import prepare_creases
from compas_curvefold.mesh.strip import strip_mesh

pytest.importorskip("qdldl")


@pytest.fixture(scope="module")
def problem():
    """The mesh, its scaled curves and positions: untouched (folded) and flattened onto z = 0."""
    curves = prepare_creases(
        pipeline.model_from_pattern(surfaces.cylinder(1.0, 0.8), pattern.parallel_waves(count=4, amplitude=0.02)).curves
    )
    mesh = strip_mesh(curves, 12)
    points = np.concatenate([c.points for c in curves])
    diagonal = float(np.linalg.norm(np.ptp(points, axis=0)))
    scaled = [CreaseCurve(c.points / diagonal, closed=c.closed) for c in curves]
    x = mesh.vertices / diagonal
    flat = np.column_stack([x[:, 0], x[:, 1], np.zeros(len(x))])
    return mesh, scaled, x, flat


def systems(problem, positions):
    """Constraints c, A and the objective's r, J of the problem at ``positions`` ("folded" or "flat")."""
    mesh, curves, x, flat = problem
    y = x if positions == "folded" else flat
    c, A = Constraints(mesh, y)(y)
    r, J = Objective(mesh, curves, x, ExactSettings())(y)
    return c, A, r, J


def rank_deficiency(A):
    """Singular values of A below 1e-8 of its largest."""
    s = np.linalg.svd(A.toarray(), compute_uv=False)
    return int(np.count_nonzero(s < 1e-8 * s.max()))


def test_the_flat_sheet_makes_the_jacobian_rank_deficient(problem):
    assert rank_deficiency(systems(problem, "folded")[1]) == 0
    assert rank_deficiency(systems(problem, "flat")[1]) > 5


def test_the_upper_triangle_assembles_the_saddle_matrix(problem):
    _, A, _, J = systems(problem, "folded")
    H = J.T @ J + 0.5 * sp.identity(J.shape[1])
    full = saddle_matrix(H, A, 1e-6).toarray()
    upper = saddle_upper(H, A, 1e-6)
    assert upper.has_canonical_format
    assert np.array_equal(upper.toarray(), np.triu(full))


def kkt_system(problem, positions, delta, mu=1e-2):
    """The KKT matrix (csc), its right-hand side and its dense solution's upper part, and J, r, A, c."""
    c, A, r, J = systems(problem, positions)
    H = J.T @ J + mu * sp.identity(J.shape[1], format="csr")
    K = saddle_matrix(H, A, delta)
    rhs = -np.concatenate([J.T @ r, c])
    return K, rhs, np.linalg.solve(K.toarray(), rhs)[: J.shape[1]], (J, r, A, c)


def relative(a, b):
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


@pytest.mark.parametrize("positions", ["folded", "flat"])
def test_ldlt_kkt_step_is_the_superlu_one(problem, positions):
    """Where the regularisation keeps the diagonal pivots stable both solve the KKT system to its conditioning."""
    K, rhs, dense, (J, r, A, c) = kkt_system(problem, positions, 1e-8)
    reference, predicted, correct_reference = kkt_step(J, r, A, c, 1e-2, 1e-8, Factoriser("superlu"))
    dx, predicted_ldlt, correct = kkt_step(J, r, A, c, 1e-2, 1e-8, Factoriser("qdldl"))
    assert np.linalg.norm(reference) > 1e-3  # a real step, not a trivial one
    assert relative(reference, dense) <= 1e-5 and relative(dx, dense) <= 1e-5
    assert relative(dx, reference) <= 1e-5
    assert predicted_ldlt == pytest.approx(predicted, rel=1e-5) and predicted < 0
    c_new = 1e-3 * np.sin(np.arange(len(c)))
    assert relative(correct(c_new), correct_reference(c_new)) <= 1e-5


@pytest.mark.parametrize("positions", ["folded", "flat"])
def test_the_unstable_regularisation_is_as_inaccurate_in_both_and_refinement_mends_both(problem, positions):
    """At delta = 1e-12 neither diagonal-pivot factorisation is accurate; refined from 1e-8 both are."""
    K, rhs, dense, (_, _, A, _) = kkt_system(problem, positions, 1e-12)
    H = K[: A.shape[1], : A.shape[1]]
    n = A.shape[1]
    errors = {}
    for method in ("superlu", "qdldl"):
        direct = factor_saddle(H, A, 1e-12, factoriser=Factoriser(method))(rhs[:n], rhs[n:])
        refined = factor_saddle(H, A, 1e-8, target=1e-12, factoriser=Factoriser(method))(rhs[:n], rhs[n:])
        errors[method] = relative(direct, dense)
        assert relative(refined, dense) <= 1e-6
    assert errors["qdldl"] <= 10.0 * errors["superlu"] and errors["superlu"] <= 10.0 * errors["qdldl"]


@pytest.mark.parametrize("positions", ["folded", "flat"])
@pytest.mark.parametrize("damping, refine", [(1e-18, True), (1e-6, False)])
def test_ldlt_projection_step_is_the_superlu_one(problem, positions, damping, refine):
    _, A, _, _ = systems(problem, positions)
    c = systems(problem, "folded")[0] + 1e-3 * np.cos(np.arange(A.shape[0]))  # off the constraints
    reference = projection_step(A, c, damping, refine, Factoriser("superlu"))
    dx = projection_step(A, c, damping, refine, Factoriser("qdldl"))
    dense = -A.T @ np.linalg.solve((A @ A.T).toarray() + damping * np.eye(A.shape[0]), c)
    assert np.linalg.norm(reference) > 1e-4
    assert relative(dx, reference) <= 1e-6
    if positions == "folded":  # full rank: the step is the dense minimum-norm one
        assert relative(dx, dense) <= 1e-6
        if refine:  # undamped: it solves the linearised constraints
            assert np.linalg.norm(A @ dx + c) <= 1e-6 * np.linalg.norm(c)


def test_one_symbolic_analysis_serves_every_matrix_of_the_pattern(problem):
    """New values and a pattern that drops entries (an inactive bound, a zero) refactorise without a new analysis."""
    c, A, r, J = systems(problem, "folded")
    factoriser = Factoriser("qdldl")
    for mu in (1.0, 1e-2, 1e-4):
        kkt_step(J, r, A, c, mu, 1e-8, factoriser)
    sparser = J.tolil()
    sparser[: J.shape[0] // 2] = 0.0
    sparser = sparser.tocsr()
    sparser.eliminate_zeros()
    dx, _, _ = kkt_step(sparser, r, A, c, 1e-2, 1e-8, factoriser)
    reference, _, _ = kkt_step(sparser, r, A, c, 1e-2, 1e-8, Factoriser("superlu"))
    assert factoriser.analyses == 1 and factoriser.factorisations == 4
    assert relative(dx, reference) <= 1e-5


@pytest.mark.parametrize("method", ["qdldl", "superlu"])
@pytest.mark.parametrize("positions", ["folded", "flat"])
def test_the_steps_of_one_iterate_at_any_damping_are_those_assembled_afresh(problem, positions, method):
    """A rejected step retried with another damping rewrites H's diagonal only, and gets the same step to the bit."""
    c, A, r, J = systems(problem, positions)
    system = KKTSystem(J, r, A, c, 1e-8, Factoriser(method))
    c_new = 1e-3 * np.sin(np.arange(len(c)))
    for mu in (1e-2, 4e-2, 1.6e-1, 1e-4):
        dx, predicted, correct = system.step(mu)
        fresh, fresh_predicted, fresh_correct = kkt_step(J, r, A, c, mu, 1e-8, Factoriser(method))
        assert np.linalg.norm(dx) > 1e-4  # a real step
        assert np.array_equal(dx, fresh) and predicted == fresh_predicted
        assert np.array_equal(correct(c_new), fresh_correct(c_new))
    assert system.factoriser.analyses == (1 if method == "qdldl" else 0)


def test_a_singular_regularisation_is_raised_and_kept_for_the_iterate():
    """Two equal constraint rows and delta = 1e-20: the first factorisation meets an exact zero pivot.

    The step is solved at the raised regularisation, and the iterate's next
    damping starts from it: a refactorisation on the kept analysis would not
    report the zero pivot, and would solve wrongly.
    """
    J, r = sp.identity(2, format="csr"), np.array([0.3, -0.2])
    A, c = sp.csr_matrix(np.array([[0.1, 0.2], [0.1, 0.2]])), np.array([1.0, 1.0])
    with pytest.raises(RuntimeError, match="quasi-definite"):
        Factoriser("qdldl")("kkt", J.T @ J + sp.identity(2), A, 1e-20)
    system = KKTSystem(J, r, A, c, 1e-20, Factoriser("qdldl"))
    for mu in (1.0, 4.0):
        dx, _, _ = system.step(mu)
        assert np.allclose(A @ dx, -c, rtol=0, atol=1e-12)
        assert np.array_equal(dx, kkt_step(J, r, A, c, mu, 1e-20, Factoriser("qdldl"))[0])
    assert system.delta == pytest.approx(1e-17)
    assert system.factoriser.factorisations == 3  # the failure at 1e-20, then one at 1e-17 per step


def test_an_unknown_factorisation_is_refused():
    with pytest.raises(ValueError, match="qdldl"):
        Factoriser("cholesky")


def test_the_solves_hold_blas_to_one_thread_and_give_the_pool_back():
    from threadpoolctl import threadpool_info
    from threadpoolctl import threadpool_limits

    from compas_curvefold.exact.linalg import one_blas_thread

    def blas_threads():
        return sorted({pool["num_threads"] for pool in threadpool_info() if pool["user_api"] == "blas"})

    inside = one_blas_thread(blas_threads)
    with threadpool_limits(limits=2, user_api="blas"):
        assert blas_threads() == [2]
        assert inside() == [1]
        assert blas_threads() == [2]
