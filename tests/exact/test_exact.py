"""Exact mode: analytic Jacobians, ring holonomy, developability, isometry and an independent refold.

The cases are built-in surfaces with crease patterns flowed onto them: a
cylinder (developable, so the creases can stay in place), a dome with rings
(closed creases, K > 0) and a saddle-dome with arcs (both signs of K).
"""

import numpy as np
import pytest
from helpers.refolding import kabsch_residual
from helpers.refolding import refold

from compas_curvefold import metrics
from compas_curvefold import pipeline
from compas_curvefold.errors import InputError
from compas_curvefold.exact.constraints import Constraints
from compas_curvefold.exact.constraints import corner_sines
from compas_curvefold.exact.levels import develop_exact
from compas_curvefold.exact.levels import fold_senses
from compas_curvefold.exact.levels import pleated_start
from compas_curvefold.exact.objective import Objective
from compas_curvefold.exact.phases import Log
from compas_curvefold.exact.phases import optimise
from compas_curvefold.exact.settings import ExactSettings
from compas_curvefold.geometry import pattern
from compas_curvefold.geometry import surfaces
from compas_curvefold.geometry.curves import CreaseCurve
from compas_curvefold.geometry.curves import prepare_creases
from compas_curvefold.io.fold import write_fold
from compas_curvefold.mesh import topology
from compas_curvefold.mesh.layout import central_face
from compas_curvefold.mesh.layout import lay_out_faces
from compas_curvefold.mesh.layout import layout_face
from compas_curvefold.mesh.strip import strip_mesh
from compas_curvefold.mesh.strip import strip_topology
from compas_curvefold.mesh.topology import crease_hinges
from compas_curvefold.metrics.fidelity import crease_deviation_own
from compas_curvefold.metrics.fidelity import crease_polylines
from compas_curvefold.metrics.measures import dihedral_angles
from compas_curvefold.pipeline import cases
from compas_curvefold.pipeline.fold import fold

CASES = {
    "cylinder-waves": lambda: (surfaces.cylinder(1.0, 0.8), pattern.parallel_waves(count=4, amplitude=0.02)),
    "bump-rings": lambda: (surfaces.bump(1.0, 0.08), pattern.concentric_rings(count=4, hole=0.4)),
    "saddle-bump-arcs": lambda: (surfaces.saddle_bump(1.0, 0.06), pattern.concentric_arcs(count=4)),
}


def case_mesh(name, divisions):
    surface, crease_pattern = CASES[name]()
    curves = prepare_creases(pipeline.model_from_pattern(surface, crease_pattern).curves)
    return strip_mesh(curves, divisions), curves, surface


@pytest.fixture(scope="module")
def solved():
    """Exact results of every case at 8 divisions, solved once."""
    out = {}
    for name in CASES:
        mesh, curves, surface = case_mesh(name, 8)
        out[name] = (mesh, curves, develop_exact(mesh, curves, surface))
    return out


# --------------------------------------------------------------------------- Jacobians


def finite_difference_jacobian(function, x, h=1e-7):
    """Central differences of a residual function of (n, 3) positions, (m, 3n)."""
    flat = x.ravel()
    columns = []
    for j in range(len(flat)):
        step = np.zeros_like(flat)
        step[j] = h
        columns.append((function((flat + step).reshape(-1, 3)) - function((flat - step).reshape(-1, 3))) / (2 * h))
    return np.column_stack(columns)


@pytest.mark.parametrize("closed", [False, True])
def test_constraint_jacobian_is_the_derivative_of_the_constraints(closed):
    mesh, curves, _ = case_mesh("bump-rings" if closed else "saddle-bump-arcs", 5)
    rng = np.random.default_rng(3)
    x = mesh.vertices + rng.normal(scale=0.01, size=mesh.vertices.shape)
    constraints = Constraints(mesh, x)
    c, A = constraints(x)
    assert A.shape == (len(c), x.size) and len(c) == constraints.m
    assert np.array_equal(constraints(x, jacobian=False), c)  # the values alone are the same bits
    expected = finite_difference_jacobian(lambda y: constraints(y, jacobian=False), x)
    assert np.allclose(A.toarray(), expected, atol=1e-6 * np.abs(expected).max())


def test_objective_jacobian_is_the_derivative_of_the_residuals():
    mesh, curves, surface = case_mesh("saddle-bump-arcs", 5)
    rng = np.random.default_rng(5)
    x = mesh.vertices + rng.normal(scale=0.002, size=mesh.vertices.shape)
    settings = ExactSettings(surface=0.5, fold_min=10.0, spacing_min=0.999)
    senses = fold_senses(mesh, pleated_start(mesh, mesh.vertices, 10.0))
    objective = Objective(mesh, curves, mesh.vertices, settings, surface, lambda p, inverse=False: p, senses)
    r, J = objective(x)
    assert np.count_nonzero(r[-len(mesh.curve_edges()[0]) :]) > 0  # the spacing bound is active somewhere
    expected = finite_difference_jacobian(lambda y: objective(y, jacobian=False), x, h=1e-8)
    assert np.allclose(J.toarray(), expected, atol=1e-4 * np.abs(expected).max())


def test_rescaled_planarity_rows_bound_the_metric():
    mesh, _, _ = case_mesh("saddle-bump-arcs", 6)
    rng = np.random.default_rng(11)
    x = mesh.vertices + rng.normal(scale=1e-4, size=mesh.vertices.shape)
    constraints = Constraints(mesh, mesh.vertices)
    constraints.rescale(x)
    rows = np.abs(constraints(x, jacobian=False)[: len(mesh.faces)])
    planarity = metrics.face_planarity(x, mesh.faces)
    assert np.all(planarity <= rows * (1 + 1e-9)) and np.all(rows <= 2.0 * planarity * (1 + 1e-9))


def wrapped_grid(rows, columns, radius):
    """A flat grid of unequal quads wrapped round a cylinder (axis y): planar quads, flat vertices."""
    rng = np.random.default_rng(2)
    u = np.cumsum(rng.uniform(0.05, 0.15, columns))
    v = np.cumsum(rng.uniform(0.05, 0.3, rows))
    uu, vv = np.meshgrid(u, v)
    points = np.column_stack([radius * np.sin(uu.ravel() / radius), vv.ravel(), radius * np.cos(uu.ravel() / radius)])
    index = np.arange(rows * columns).reshape(rows, columns)
    faces = np.stack([index[:-1, :-1], index[:-1, 1:], index[1:, 1:], index[1:, :-1]], axis=-1).reshape(-1, 4)
    return points, faces


def test_layout_keeps_edges_and_diagonals_of_a_developable_mesh_to_round_off():
    points, faces = wrapped_grid(9, 40, 0.3)
    flat = lay_out_faces(points, faces, start=len(faces) // 2)
    edges, _ = topology.edges_from_faces(faces)
    diagonals = np.concatenate([faces[:, [0, 2]], faces[:, [1, 3]]])
    assert metrics.edge_length_drift(points, flat, edges).max() <= 1e-14
    assert metrics.edge_length_drift(points, flat, diagonals).max() <= 1e-14
    assert metrics.flat_overlaps(flat, faces) == 0


def test_layout_of_a_ring_starts_opposite_its_longest_rulings(solved):
    mesh, _, result = solved["bump-rings"]
    x = result.mesh.vertices
    face = layout_face(mesh, x)
    columns = mesh.rows.shape[1]
    assert face // columns == central_face(mesh) // columns
    shortest = np.linalg.norm(x[mesh.rows[1:]] - x[mesh.rows[:-1]], axis=2).min(axis=0)
    seam = (face % columns + columns // 2 + np.arange(-1, 3)) % columns
    others = (np.arange(columns)[:, None] + np.arange(-1, 3)[None, :]) % columns
    assert shortest[seam].min() == shortest[others].min(axis=1).max()
    assert shortest[seam].min() > shortest.min() or np.ptp(shortest) == 0
    flat_mesh, _, _ = case_mesh("saddle-bump-arcs", 6)
    assert layout_face(flat_mesh, flat_mesh.vertices) == central_face(flat_mesh)


def test_dihedral_gradients_are_the_derivatives_of_the_angles():
    mesh, _, _ = case_mesh("saddle-bump-arcs", 5)
    x = pleated_start(mesh, mesh.vertices, 12.0)
    hinges = crease_hinges(mesh)
    angle, grads = dihedral_angles(x, *hinges)
    for k in range(4):
        for axis in range(3):
            # a vertex may serve several hinges: difference each hinge on its own
            for h in range(hinges.shape[1]):
                plus, minus = x.copy(), x.copy()
                plus[hinges[k, h], axis] += 1e-7
                minus[hinges[k, h], axis] -= 1e-7
                one = hinges[:, h : h + 1]
                fd = (dihedral_angles(plus, *one)[0] - dihedral_angles(minus, *one)[0])[0] / 2e-7
                assert abs(fd - grads[k][h, axis]) <= 1e-5 * (1.0 + abs(fd))
    assert np.all(np.abs(angle) > 0)


def test_dihedral_angles_are_the_fold_angles_on_planar_quads(solved):
    mesh, _, result = solved["saddle-bump-arcs"]
    x = result.mesh.vertices
    angle, _ = dihedral_angles(x, *crease_hinges(mesh))
    inner = (mesh.edge_kind == "crease") & (mesh.edge_faces[:, 1] >= 0)
    measured = metrics.fold_angles(x, mesh.faces, mesh.edges, mesh.edge_faces)[inner]
    assert np.allclose(-np.degrees(angle), measured, atol=1e-6)


def test_fold_senses_alternate_with_the_pleat():
    mesh, _, _ = case_mesh("saddle-bump-arcs", 6)
    senses = fold_senses(mesh, pleated_start(mesh, mesh.vertices, 10.0))
    curve = mesh.edge_curve[(mesh.edge_kind == "crease") & (mesh.edge_faces[:, 1] >= 0)]
    per_curve = [senses[curve == i][0] for i in np.unique(curve)]
    assert all(np.all(senses[curve == i] == s) for i, s in zip(np.unique(curve), per_curve))
    assert all(a == -b for a, b in zip(per_curve[:-1], per_curve[1:]))


# --------------------------------------------------------------------------- ring holonomy


def ring_band(radii, heights, count):
    """A strip mesh of horizontal rings (outermost first) with vertex k at angle 2 pi k / count on every ring."""
    faces, edges, edge_faces, kind, curve, npc = strip_topology(len(radii), count, closed=True)
    t = 2 * np.pi * np.arange(count) / count
    rings = [np.column_stack([r * np.cos(t), r * np.sin(t), np.full(count, z)]) for r, z in zip(radii, heights)]
    mesh = strip_mesh([CreaseCurve(np.vstack([p, p[:1]]), closed=True) for p in rings], count)
    return mesh.with_vertices(np.concatenate(rings))


@pytest.mark.parametrize(
    "heights, flat_closes",
    [
        ([0.0, 0.0, 0.0], True),  # a planar annulus: its own flat pattern
        ([0.0, 0.3, 0.6], False),  # a cone band: developable, but it unrolls to a sector
        ([0.0, 1.0, 2.0], False),  # with equal radii, a cylinder band: it unrolls to a strip
    ],
)
def test_ring_holonomy_detects_bands_that_do_not_close_flat(heights, flat_closes):
    radii = [1.0, 0.8, 0.6] if heights[1] < 1.0 else [1.0, 1.0, 1.0]
    mesh = ring_band(radii, heights, 24)
    x = mesh.vertices
    assert metrics.face_planarity(x, mesh.faces).max() < 1e-12
    assert np.nanmax(metrics.angle_defects(x, mesh.faces)) < 1e-12
    holonomy = Constraints(mesh, x)(x, jacobian=False)[-3:]
    drift = metrics.edge_length_drift(x, lay_out_faces(x, mesh.faces), mesh.edges).max()
    if flat_closes:
        assert np.abs(holonomy).max() < 1e-12 and drift < 1e-12
    else:
        assert np.abs(holonomy).max() > 1e-2 and drift > 1e-3


# --------------------------------------------------------------------------- exact solves


@pytest.mark.parametrize("name", list(CASES))
def test_folded_mesh_is_exactly_developable_and_lays_out_isometrically(solved, name):
    mesh, curves, result = solved[name]
    folded, flat = result.mesh.vertices, result.flat
    assert result.converged
    assert metrics.face_planarity(folded, mesh.faces).max() <= 1e-10
    assert np.nanmax(metrics.angle_defects(folded, mesh.faces)) <= 1e-10
    assert metrics.edge_length_drift(folded, flat, mesh.edges).max() <= 1e-12
    assert metrics.flat_overlaps(flat, mesh.faces) == 0
    assert metrics.clockwise_faces(flat, mesh.faces) == 0
    assert corner_sines(np.column_stack([flat, np.zeros(len(flat))]), mesh.faces).min() > 0


@pytest.mark.parametrize("name", list(CASES))
def test_history_records_every_phase_and_ends_on_the_tolerances(solved, name):
    _, _, result = solved[name]
    history = result.history
    deep = 2 * len(ExactSettings().fold_starts)  # tried on the coarsest level when the plain starts come back unfolded
    starts = len(history["iteration"]) - result.iterations  # one start row per start
    assert starts in (2, 2 + deep)
    assert set(history["phase"]) <= {0.0, 1.0, 2.0} and history["phase"][-1] == 2.0
    assert set(history["start"]) <= set(range(max(2, deep))) and {0.0, 1.0} <= set(history["start"])
    assert history["planarity_max"][-1] <= 1e-10 and history["angle_defect_max"][-1] <= 1e-10
    assert np.all(np.diff(history["seconds"]) >= 0)


def test_fold_bound_keeps_the_creases_folding():
    mesh, curves, surface = case_mesh("saddle-bump-arcs", 8)
    settings = ExactSettings(fold=1.0)
    result = develop_exact(mesh, curves, surface, settings)
    assert result.converged
    angle, _ = dihedral_angles(result.mesh.vertices, *crease_hinges(mesh))
    assert np.degrees(np.abs(angle)).min() >= 0.9 * settings.fold_min
    assert metrics.edge_length_drift(result.mesh.vertices, result.flat, mesh.edges).max() <= 1e-12


def _worst_own_deviation(mesh, curves, vertices):
    """Largest distance of a crease polyline of ``vertices`` from its own design curve / the design diagonal."""
    design = [c.points for c in curves]
    diagonal = float(np.linalg.norm(np.ptp(np.concatenate(design), axis=0)))
    polylines = crease_polylines(vertices, mesh.edges, mesh.edge_curve, len(curves))
    return crease_deviation_own(polylines, design, diagonal)["crease_deviation_max"]


def test_developable_target_keeps_the_creases_in_place(solved):
    mesh, curves, result = solved["cylinder-waves"]
    untouched = _worst_own_deviation(mesh, curves, mesh.vertices)  # the crease chords' own sag
    assert _worst_own_deviation(mesh, curves, result.mesh.vertices) <= untouched


def test_start_positions_are_used_and_checked():
    mesh, curves, surface = case_mesh("cylinder-waves", 6)
    result = develop_exact(mesh, curves, surface, ExactSettings(pleat=0.0), start=mesh.vertices)
    assert result.converged
    with pytest.raises(InputError, match="start positions"):
        develop_exact(mesh, curves, surface, start=mesh.vertices[:-1])


@pytest.mark.parametrize(
    "changes",
    [
        {"planarity_tol": 0.0},
        {"crease": -1.0},
        {"fairness": float("nan")},
        {"fold": -1.0},
        {"fold_min": 95.0},
        {"pleat": 75.0},
        {"spacing": -1.0},
        {"spacing_min": 1.5},
        {"max_iterations": 0},
        {"coarsest": 2},
    ],
)
def test_bad_settings_are_input_errors(changes):
    settings = ExactSettings(**changes)
    with pytest.raises(InputError):
        settings.check()
    assert ExactSettings().as_dict()["planarity_tol"] == 1e-10


def test_surface_weight_needs_a_surface():
    mesh, curves, _ = case_mesh("cylinder-waves", 4)
    with pytest.raises(InputError, match="surface"):
        develop_exact(mesh, curves, None, ExactSettings(surface=1.0))


DEVELOPABILITY = (
    "planarity_max",
    "angle_defect_max",
    "edge_length_drift_max",
    "flatness_max",
    "flat_overlaps",
    "assignment_errors",
    "flat_clockwise_faces",
)


def developability_failures(report):
    """The failed exact limits that are about developability and the flat layout (not about folding or fidelity)."""
    return [line for line in metrics.check_limits(report, "exact") if line.split()[0] in DEVELOPABILITY]


@pytest.mark.parametrize(
    "name, worst",
    [
        ("hypar-arcs", 0.03),
        ("cylinder-waves", 1e-3),
        ("bump-rings", 0.03),
        ("bump-arcs", 0.03),
        ("saddle-bump-arcs", 0.03),
    ],
)
def test_built_in_cases_are_exactly_developable_at_the_default_divisions(name, worst):
    result = fold(cases.case_model(name), divisions=32, mode="exact")
    report = result.report
    assert report["converged"] is True
    assert developability_failures(report) == []
    assert report["crease_deviation_max"] <= worst


def test_a_sheet_that_does_not_fold_fails_the_fold_and_fidelity_limits():
    """An unfolded sheet is developable and near the design, yet the harness must not pass it."""
    result = fold(cases.case_model("bump-rings"), divisions=16, mode="exact")
    report = result.report
    assert developability_failures(report) == []
    assert report["unfolded_crease_fraction"] == 1.0 and report["crease_fold_median_min"] < 1.0
    assert report["fidelity_gain_rms"] < 1.5  # no better than a flat sheet on the design's plane
    assert {"crease_fold_median_min", "fidelity_gain_rms", "surface_gain_rms"} <= set(report["limits_failed"])


def test_waves_on_the_hypar_cannot_stay_on_their_curves():
    """Their in-sheet curvature changes sign where the hypar bends them out of the sheet: exact mode says so."""
    result = fold(cases.case_model("hypar-waves"), divisions=16, mode="exact")
    report = result.report
    assert report["converged"] is True
    assert developability_failures(report) == []
    assert "crease_deviation_max" in report["limits_failed"]
    assert report["crease_report"][0]["deviation_max"] == pytest.approx(report["crease_deviation_max"], rel=1e-6)


def test_pipeline_exact_mode_meets_the_exact_limits_on_a_developable_target():
    surface, crease_pattern = CASES["cylinder-waves"]()
    result = fold(pipeline.model_from_pattern(surface, crease_pattern), divisions=24, mode="exact")
    report = result.report
    assert report["mode"] == "exact" and report["converged"] is True
    assert developability_failures(report) == []
    assert report["crease_deviation_max"] <= 1e-3
    assert [entry["curve"] for entry in report["crease_report"]] != []


# --------------------------------------------------------------------------- independent consumer


@pytest.mark.parametrize("name", list(CASES))
def test_rabbit_ear_refolds_the_exact_pattern_onto_the_folded_mesh(rabbit_ear, solved, tmp_path, name):
    _, curves, solution = solved[name]
    result = pipeline.fold_result(solution.mesh, solution.flat, curves)
    result.report = {"mode": "exact"}
    path = tmp_path / "pattern.fold"
    write_fold(path, result)
    refolded = refold(rabbit_ear, path)
    assert refolded.shape == result.folded.shape
    assert kabsch_residual(refolded, result.folded) <= 1e-9 * result.diagonal


def test_division_levels_halve_down_to_the_coarsest():
    from compas_curvefold.exact.levels import division_levels

    assert division_levels(32, 16) == [16, 32]
    assert division_levels(24, 16) == [24]
    assert division_levels(100, 16) == [25, 50, 100]
    assert division_levels(8, 16) == [8]
    assert division_levels(16384, 16)[0] == 16 and len(division_levels(16384, 16)) == 11


@pytest.mark.parametrize("name", ["saddle-bump-arcs", "bump-rings"])
def test_a_developable_mesh_stays_developable_when_carried_to_twice_the_divisions(name, solved):
    from compas_curvefold.exact.levels import prolong

    coarse, curves, result = solved[name]
    fine = strip_mesh(curves, 2 * coarse.divisions)
    x = prolong(result.mesh.vertices, coarse, fine)
    assert metrics.face_planarity(x, fine.faces).max() <= 1e-12
    assert np.nanmax(metrics.angle_defects(x, fine.faces)) <= 1e-12
    # every coarse vertex is a fine vertex, the others lie on the coarse crease edges
    assert np.array_equal(x[fine.rows[:, ::2]], result.mesh.vertices[coarse.rows])


def test_the_solve_refines_level_by_level_and_records_them():
    mesh, curves, surface = case_mesh("saddle-bump-arcs", 32)
    result = develop_exact(mesh, curves, surface)
    levels = sorted(set(result.history["divisions"]))
    assert levels == [16.0, 32.0] and result.history["divisions"][-1] == 32.0
    assert result.converged and result.mesh.vertices.shape == mesh.vertices.shape


@pytest.mark.parametrize("name", ["hypar-arcs", "hypar-strong-arcs"])
def test_a_level_reached_by_an_inexact_halving_is_projected_to_round_off_before_a_nested_one(name):
    """42 divisions from 10: 11 -> 21 does not nest (a fine quad straddles a coarse ruling), 21 -> 42 does.

    The 21-division level ends at the SQP's tolerance (1e-6) unless it is
    projected on: the 42-division level then starts at round-off.
    """
    model = cases.case_model(name)
    curves = prepare_creases(model.curves)
    result = develop_exact(strip_mesh(curves, 42), curves, model.surface, ExactSettings(coarsest=10))
    divisions, phase = np.asarray(result.history["divisions"]), np.asarray(result.history["phase"])
    constraint = np.asarray(result.history["constraint_max"])
    assert sorted(set(divisions)) == [11.0, 21.0, 42.0]
    assert np.any((divisions == 21) & (phase == 2))  # the projection ran on the level that did not nest
    assert not np.any((divisions == 11) & (phase == 2))
    assert constraint[np.flatnonzero(divisions == 42)[0]] <= 1e-13
    assert result.converged


def test_negligible_bounds_the_model_decrease_of_every_damped_sqp_step(solved):
    from compas_curvefold.exact.levels import _level
    from compas_curvefold.exact.levels import _Scale
    from compas_curvefold.exact.linalg import kkt_step
    from compas_curvefold.exact.phases import negligible

    mesh, curves, result = solved["saddle-bump-arcs"]
    scale = _Scale(np.concatenate([c.points for c in curves]))
    scaled = [CreaseCurve(scale(c.points, inverse=True)) for c in curves]
    x = scale(result.mesh.vertices, inverse=True)
    design = scale(mesh.vertices, inverse=True) + [0.0, 0.0, 0.02]  # the creases lifted off the fold
    level = _level(mesh.with_vertices(scale(design)), scaled, scale, x, result.settings, None, x)
    r, J = level.objective(x)
    c, A = level.constraints(x)
    bound = float((J.T @ r) @ (J.T @ r))
    f = 0.5 * float(r @ r)
    skipped = []
    for mu in 10.0 ** np.arange(-2.0, 9.0):
        _, predicted, _ = kkt_step(J, r, A, c, mu, 1e-12)
        assert -predicted <= (1.0 + 1e-6) * bound / (2.0 * mu)
        if negligible(J, r, mu, 1e-3):
            assert -predicted <= 1e-3 * f  # where the bound says no step gains objective_tol, the step gains less
            skipped.append(mu)
    assert 0 < len(skipped) < 11 and skipped[-1] == 1e8  # some dampings, the largest ones
    # the SQP started at such a damping takes no step and keeps the damping
    log = Log(0.0)
    same, mu = optimise(level, log, x, skipped[0], 3, skip_negligible=True)
    assert same is x and mu == skipped[0] and log.iterations == 0


def test_closely_spaced_creases_fold_with_a_deeper_pleat():
    """25 arcs, four times closer than the reference's: a 30 degree pleat keeps every crease folding."""
    surface = cases.CASES["hypar-arcs"].surface()
    curves = prepare_creases(pipeline.model_from_pattern(surface, pattern.concentric_arcs(count=25)).curves)
    mesh = strip_mesh(curves, 32)
    result = develop_exact(mesh, curves, surface, ExactSettings(pleat=30.0))
    assert result.converged
    assert _worst_own_deviation(mesh, curves, result.mesh.vertices) <= 0.01
    angle, _ = dihedral_angles(result.mesh.vertices, *crease_hinges(mesh))
    assert np.degrees(np.abs(angle)).min() >= 1.0  # no crease stops folding
