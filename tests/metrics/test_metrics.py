"""The validation harness against meshes whose figures are known in closed form.

Two exactly developable quad strips serve as references:

* ``cylinder_strip``: a strip on a circular cylinder with rulings along the
  axis; its flat pattern is the unrolled rectangle (chord lengths across), so
  every quad is planar and isometric, and every ruling folds by the arc step.
* ``reflected_fold``: a genuine curved fold by the reflection construction, a
  general cylinder (generators along z) cut by a tilted plane with the part
  above the cut mirrored in it; mirroring keeps lengths, so the unrolled
  cylinder is the exact flat pattern.  The crease folds by twice the angle
  between the facet and the mirror plane.
"""

import json
import math

import numpy as np
import pytest
from helpers.references import MIRROR_NORMAL
from helpers.references import base_curve
from helpers.references import brute_edges
from helpers.references import cube
from helpers.references import cylinder_result
from helpers.references import cylinder_strip
from helpers.references import grid_faces
from helpers.references import hinge
from helpers.references import kinds_and_curves
from helpers.references import reflected_fold
from helpers.references import reflected_result
from helpers.references import rotation
from hypothesis import given
from hypothesis import settings
from hypothesis import strategies as st

from compas_curvefold import metrics
from compas_curvefold.errors import InputError
from compas_curvefold.mesh import topology
from compas_curvefold.mesh.strip import untouched_strip

# --------------------------------------------------------------------------- builders


# --------------------------------------------------------------------------- angles and defects


def test_cube_vertices_have_defect_half_pi():
    points, faces = cube()
    assert np.allclose(metrics.corner_angle_sums(points, faces), 1.5 * np.pi)
    assert not topology.boundary_vertices(faces, 8).any()
    assert np.allclose(metrics.angle_defects(points, faces), np.pi / 2)


def test_pyramid_apex_defect_and_boundary_nan():
    h = 0.7
    points = np.array([[0, 0, h], [1, 1, 0], [-1, 1, 0], [-1, -1, 0], [1, -1, 0]], dtype=float)
    faces = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1]])
    defects = metrics.angle_defects(points, faces)
    apex_angle = math.acos(h * h / (2 + h * h))
    assert defects[0] == pytest.approx(2 * math.pi - 4 * apex_angle, abs=1e-14)
    assert np.isnan(defects[1:]).all()
    assert topology.boundary_vertices(faces, 5).tolist() == [False, True, True, True, True]


def test_flat_grid_has_no_defect():
    faces = grid_faces(4, 5)
    i, j = np.divmod(np.arange(20), 5)
    points = np.column_stack([j * 0.3 + 0.1 * i, i * 0.7, np.zeros(20)])
    defects = metrics.angle_defects(points, faces)
    interior = ~topology.boundary_vertices(faces, 20)
    assert interior.sum() == 6
    assert np.allclose(defects[interior], 0.0, atol=1e-14)
    assert np.isnan(defects[~interior]).all()


# --------------------------------------------------------------------------- planarity, normals


def test_saddle_quad_planarity():
    h = 0.3
    points = np.array([[1, 1, h], [-1, 1, -h], [-1, -1, h], [1, -1, -h]])
    assert metrics.face_planarity(points, np.array([[0, 1, 2, 3]]))[0] == pytest.approx(h / math.sqrt(8), rel=1e-12)


def test_planar_quads_and_triangles_have_zero_planarity():
    folded, _, faces, _ = reflected_fold()
    assert metrics.face_planarity(folded, faces).max() < 1e-14
    triangles = np.array([[0, 1, 2], [3, 4, 5]])
    assert metrics.face_planarity(np.random.default_rng(1).normal(size=(6, 3)), triangles).max() < 1e-14


def test_face_normals_follow_vertex_order():
    points = np.array([[0, 0, 0], [2, 0, 0], [2, 1, 0], [0, 1, 0]], dtype=float)
    assert np.allclose(topology.face_normals(points, np.array([[0, 1, 2, 3], [3, 2, 1, 0]])), [[0, 0, 1], [0, 0, -1]])


# --------------------------------------------------------------------------- edges


def test_edges_from_faces_matches_a_plain_loop():
    faces = grid_faces(4, 5)
    edges, edge_faces = topology.edges_from_faces(faces)
    reference_edges, reference_faces = brute_edges(faces)
    assert np.array_equal(edges, reference_edges)
    assert np.array_equal(edge_faces, reference_faces)
    assert len(edges) == 3 * 5 + 4 * 4


def test_edges_from_faces_left_face_traverses_forward():
    faces = grid_faces(3, 6, closed=True)
    edges, edge_faces = topology.edges_from_faces(faces)
    for (a, b), (left, right) in zip(edges.tolist(), edge_faces.tolist()):
        loop = faces[left].tolist()
        assert loop[(loop.index(a) + 1) % 4] == b
        if right >= 0:
            loop = faces[right].tolist()
            assert loop[(loop.index(b) + 1) % 4] == a
    assert (edge_faces[:, 1] < 0).sum() == 12


def test_edge_faces_for_any_orientation_and_unknown_edges():
    faces = grid_faces(3, 3)
    edges, edge_faces = topology.edges_from_faces(faces)
    query = np.vstack([edges[::-1, ::-1], [[0, 8]]])
    found = topology.edge_faces_for(faces, query)
    assert np.array_equal(found[:-1], edge_faces[::-1])
    assert found[-1].tolist() == [-1, -1]


def test_non_manifold_edge_is_input_error():
    faces = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]])
    with pytest.raises(InputError, match="non-manifold"):
        topology.edges_from_faces(faces)


# --------------------------------------------------------------------------- fold angles


@pytest.mark.parametrize("degrees", [1.0, 30.0, 90.0, 135.0, 179.0])
def test_valley_hinge_is_positive_and_mountain_negative(degrees):
    for sign in (1, -1):
        folded, _, faces = hinge(sign * math.radians(degrees))
        edges, edge_faces = topology.edges_from_faces(faces)
        angles = metrics.fold_angles(folded, faces, edges, edge_faces)
        hinge_edge = np.flatnonzero(edge_faces[:, 1] >= 0)
        assert angles[hinge_edge] == pytest.approx([sign * degrees], abs=1e-10)
        assert np.all(angles[edge_faces[:, 1] < 0] == 0.0)
        reversed_edges = edges[:, ::-1]
        assert np.allclose(metrics.fold_angles(folded, faces, reversed_edges, edge_faces), angles, atol=1e-12)


def test_cylinder_rulings_fold_by_the_arc_step():
    sweep, columns = 1.6, 9
    folded, _, faces, _ = cylinder_strip(sweep=sweep, columns=columns)
    edges, edge_faces = topology.edges_from_faces(faces)
    angles = metrics.fold_angles(folded, faces, edges, edge_faces)
    kind, _ = kinds_and_curves(edges, edge_faces, columns)
    step = math.degrees(sweep / (columns - 1))
    assert np.allclose(angles[kind == "ruling"], step, atol=1e-10)
    assert np.allclose(angles[kind != "ruling"], 0.0, atol=1e-10)


def test_reflected_crease_folds_twice_the_facet_mirror_angle():
    columns = 13
    folded, _, faces, _ = reflected_fold(columns)
    edges, edge_faces = topology.edges_from_faces(faces)
    angles = metrics.fold_angles(folded, faces, edges, edge_faces)
    base = base_curve(np.linspace(-1.0, 1.0, columns))
    chords = np.diff(base, axis=0)
    normals = np.cross(chords, [0, 0, 1])
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    cosine = normals @ MIRROR_NORMAL
    expected = np.degrees(2 * np.arccos(np.abs(cosine))) * np.sign(-MIRROR_NORMAL[2] * cosine)
    for j in range(columns - 1):
        edge = np.flatnonzero(np.all(np.sort(edges, axis=1) == [columns + j, columns + j + 1], axis=1))
        assert angles[edge] == pytest.approx([expected[j]], abs=1e-9)
    assert np.all(np.abs(expected) > 10)


def test_reflected_rulings_fold_by_the_turning_of_the_section():
    columns = 13
    folded, _, faces, _ = reflected_fold(columns)
    edges, edge_faces = topology.edges_from_faces(faces)
    angles = metrics.fold_angles(folded, faces, edges, edge_faces)
    base = base_curve(np.linspace(-1.0, 1.0, columns))
    chords = np.diff(base, axis=0)
    unit = chords / np.linalg.norm(chords, axis=1, keepdims=True)
    normals = np.cross(unit, [0, 0, 1])
    turn = np.degrees(np.arccos(np.clip(np.sum(unit[:-1] * unit[1:], axis=1), -1, 1)))
    towards_normal = np.sum(normals[:-1] * chords[1:], axis=1) > 0
    expected = np.where(towards_normal, turn, -turn)
    for j in range(1, columns - 1):
        edge = np.flatnonzero(np.all(np.sort(edges, axis=1) == [j, columns + j], axis=1))
        assert angles[edge] == pytest.approx([expected[j - 1]], abs=1e-9)


def test_assign_mountain_valley():
    angles = np.array([12.0, -3.0, 0.0, 5.0, 0.0, -0.0])
    kinds = np.array(["crease", "ruling", "ruling", "boundary", "boundary", "crease"])
    assert metrics.assign_mountain_valley(angles, kinds).tolist() == ["V", "M", "F", "B", "B", "F"]


# --------------------------------------------------------------------------- isometry, flat pattern


def test_edge_length_drift_of_a_scaled_pattern():
    folded, flat, faces, _ = cylinder_strip()
    edges, _ = topology.edges_from_faces(faces)
    assert metrics.edge_length_drift(folded, flat, edges).max() < 1e-14
    assert np.allclose(metrics.edge_length_drift(folded, 1.01 * flat, edges), 0.01, atol=1e-12)


def test_flatness():
    square = np.array([[1, 1, 0.2], [-1, 1, -0.2], [-1, -1, 0.2], [1, -1, -0.2]])
    assert metrics.flatness(square[:, :2], 1.0) == 0.0
    assert metrics.flatness(square, 2.0) == pytest.approx(0.1, rel=1e-12)
    tilted = np.random.default_rng(3).normal(size=(20, 2))
    plane = np.column_stack([tilted, tilted @ [0.4, -1.3] + 2.0])
    assert metrics.flatness(plane, 1.0) < 1e-14


def test_flat_overlaps_count_pairs_not_touching_neighbours():
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
    flat = np.vstack([square, square + [1, 0], square + [2, 1], square + [0.5, 0.5], square + [3.5, 0]])
    faces = np.arange(20).reshape(5, 4)
    # face 3 overlaps faces 0 and 1; 1 and 2 touch at a corner; 0 and 1 share an edge; 4 is alone
    assert metrics.flat_overlaps(flat, faces) == 2
    assert metrics.flat_overlaps(flat, faces[[0, 1, 2, 4]]) == 0


def test_clockwise_faces_counts_flipped_faces():
    _, flat, faces, _ = cylinder_strip()
    assert metrics.clockwise_faces(flat, faces) == 0
    flipped = faces.copy()
    flipped[[1, 5]] = flipped[[1, 5], ::-1]
    assert metrics.clockwise_faces(flat, flipped) == 2
    assert topology.face_areas_signed(flat, faces).min() > 0


# --------------------------------------------------------------------------- design fidelity


def brute_distance(points, polylines):
    """Distance from each point to the nearest segment, one segment at a time."""
    best = np.full(len(points), np.inf)
    for polyline in polylines:
        for a, b in zip(polyline[:-1], polyline[1:]):
            t = np.clip((points - a) @ (b - a) / max((b - a) @ (b - a), 1e-300), 0, 1)
            best = np.minimum(best, np.linalg.norm(points - (a + t[:, None] * (b - a)), axis=1))
    return best


def test_distance_to_polylines_exact_cases():
    line = np.column_stack([np.linspace(0, 10, 11), np.zeros(11), np.zeros(11)])
    points = np.array([[3.3, 0.25, 0], [12.0, 0, 0], [-1, 0, 1], [5.5, 0, 0]])
    assert np.allclose(metrics.distance_to_polylines(points, [line]), [0.25, 2.0, math.sqrt(2), 0.0])


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_distance_to_polylines_matches_brute_force(seed):
    rng = np.random.default_rng(seed)
    # uneven segments: a few long ones among many short ones defeat the nearest-midpoint guess
    polylines = [np.cumsum(rng.normal(size=(rng.integers(2, 30), 3)) * rng.choice([0.05, 3.0], (1, 1)), axis=0)]
    polylines.append(np.array([[0, 0, 0], [8.0, 0, 0], [8.0, 0.1, 0], [8.1, 0.1, 0]]) + rng.normal(size=3))
    points = rng.normal(scale=4.0, size=(40, 3))
    assert np.allclose(
        metrics.distance_to_polylines(points, polylines, candidates=2), brute_distance(points, polylines)
    )


def test_crease_deviation_and_design_coverage_of_the_cylinder():
    radius, sweep, columns = 1.0, 1.6, 9
    folded, _, _, design = cylinder_strip(radius, sweep, columns)
    diagonal = np.linalg.norm(np.ptp(np.concatenate(design), axis=0))
    worst, rms = metrics.crease_deviation(folded, design, diagonal)
    assert worst < 1e-15 and rms < 1e-15
    rows = folded.reshape(3, columns, 3)
    sagitta = radius * (1 - math.cos(sweep / (columns - 1) / 2))
    assert metrics.design_coverage(list(rows), design, diagonal) == pytest.approx(sagitta / diagonal, rel=1e-9)
    lifted = folded + [0, 0, 0.01]
    assert metrics.crease_deviation(lifted, design, diagonal)[0] == pytest.approx(0.01 / diagonal, rel=0.05)


def test_untouched_strip_divides_at_equal_arc_length():
    line = np.array([[0, 0, 0], [0.1, 0, 0], [1.0, 0, 0], [3.0, 0, 0]])
    ring = np.array([[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0]], dtype=float)
    points = untouched_strip([line, line + [0, 1, 0]], 4, closed=False)
    assert np.allclose(points[:4, 0], [0, 1, 2, 3]) and np.allclose(points[4:, 1], 1)
    for curve in (ring, np.vstack([ring, ring[:1]])):
        assert np.allclose(untouched_strip([curve], 8, closed=True)[::2], ring)


# --------------------------------------------------------------------------- measure and limits


def test_measure_exact_strips_pass_exact_limits():
    for result in (cylinder_result(), reflected_result()):
        report = metrics.measure(result, metrics.untouched_baseline(result))
        assert report["planarity_max"] < 1e-14
        assert report["angle_defect_max"] < 1e-13
        assert report["edge_length_drift_max"] < 1e-14
        assert report["flat_overlaps"] == 0 and report["flat_clockwise_faces"] == 0
        assert report["assignment_errors"] == 0
        assert report["fold_angle_error_max"] < 1e-9
        design = result.design_curves
        diagonal = float(np.linalg.norm(np.ptp(np.concatenate(design), axis=0)))
        crease_vertices = np.unique(result.edges[result.edge_curve >= 0])
        assert metrics.crease_deviation(result.folded[crease_vertices], design, diagonal)[0] < 1e-14
        assert report["vertices"] == len(result.folded) and report["faces"] == len(result.faces)
    # Both are exact, but only the reflected fold folds its crease: the cylinder strip's crease stays flat.
    # Neither has a target surface, so the surface gain cannot be judged and fails.
    judged = {}
    for name, result in (("reflected", reflected_result()), ("cylinder", cylinder_result())):
        judged[name] = metrics.check_limits(metrics.measure(result, metrics.untouched_baseline(result)), "exact")
    assert [line.split()[0] for line in judged["reflected"]] == ["surface_gain_rms"]
    assert [line.split()[0] for line in judged["cylinder"]] == ["crease_fold_median_min", "surface_gain_rms"]
    # Between its vertices a crease edge is a chord of its design curve: the sampled deviation is the chords' sag.
    report = metrics.measure(cylinder_result())
    sag = 1.0 - math.cos(1.6 / 8 / 2)
    diagonal = float(np.linalg.norm(np.ptp(np.concatenate(cylinder_strip()[3]), axis=0)))
    assert report["crease_deviation_max"] == pytest.approx(sag / diagonal, rel=1e-3)


def test_measure_report_is_plain_json():
    result = reflected_result()
    report = metrics.measure(result, metrics.untouched_baseline(result))
    assert json.loads(json.dumps(report, allow_nan=False)) == report
    plain = (int, float, type(None), list)
    assert all(isinstance(value, plain) for value in report.values())
    assert all(
        type(value) in (int, float, str, type(None)) for crease in report["crease_folds"] for value in crease.values()
    )
    assert {
        "baseline_planarity_max",
        "planarity_gain",
        "baseline_angle_defect_total",
        "angle_defect_total_ratio",
    } <= set(report)


def test_measure_baseline_gains():
    result = reflected_result()
    points, faces = metrics.untouched_baseline(result)
    report = metrics.measure(result, (points, faces))
    baseline_max = metrics.face_planarity(points, faces).max()
    assert baseline_max > 1e-4
    assert report["baseline_planarity_max"] == pytest.approx(baseline_max)
    assert report["planarity_gain"] == pytest.approx(baseline_max / max(report["planarity_max"], 1e-300))
    defects = metrics.angle_defects(points, faces)
    assert report["baseline_angle_defect_total"] == pytest.approx(np.nansum(defects))


def test_measure_catches_a_noisy_fold():
    result = reflected_result()
    rng = np.random.default_rng(7)
    result.folded = result.folded + rng.normal(scale=1e-3, size=result.folded.shape)
    report = metrics.measure(result)
    assert report["planarity_max"] > 1e-5
    assert report["angle_defect_max"] > 1e-5
    assert report["edge_length_drift_max"] > 1e-5
    assert report["fold_angle_error_max"] > 1e-3
    failures = metrics.check_limits(report, "exact")
    assert any(line.startswith("planarity_max") for line in failures)
    assert any(line.startswith("angle_defect_max") for line in failures)


def test_assignment_errors_from_labels_and_signs():
    result = reflected_result()
    crease = np.flatnonzero(result.edge_kind == "crease")[0]
    boundary = np.flatnonzero(result.edge_kind == "boundary")[0]
    result.assignment = result.assignment.copy()
    result.assignment[crease] = "M" if result.assignment[crease] == "V" else "V"
    result.assignment[boundary] = "M"
    # the flipped crease contradicts both its stored and its measured angle; the boundary edge has one face
    assert metrics.measure(result)["assignment_errors"] == 3


def test_fold_angle_error_against_stored_angles():
    result = reflected_result()
    result.fold_angle = result.fold_angle.copy()
    ruling = np.flatnonzero(result.edge_kind == "ruling")[2]
    result.fold_angle[ruling] += 0.5
    assert metrics.measure(result)["fold_angle_error_max"] == pytest.approx(0.5, abs=1e-9)


def test_crease_vertices_are_those_along_curves():
    result = reflected_result()
    result.folded = result.folded.copy()
    result.folded[13 + 6] += [0.0, 0.0, 0.02]
    report = metrics.measure(result)
    diagonal = np.linalg.norm(np.ptp(np.concatenate(result.design_curves), axis=0))
    assert report["crease_deviation_max"] > 0.5 * 0.02 / diagonal
    result.edge_curve = np.full(len(result.edges), -1)
    assert metrics.measure(result)["crease_deviation_max"] is None


def test_check_limits_lines():
    report = {
        "planarity_gain": 2.1,
        "angle_defect_max": 0.01,
        "edge_length_drift_max": 0.04,
        "flatness_max": 0.0,
        "flat_overlaps": 2,
        "crease_deviation_max": float("nan"),
        "design_coverage_max": None,
        "assignment_errors": 0,
    }
    failures = metrics.check_limits(report, "kangaroo")
    assert failures == [
        "planarity_gain 2.1 < 3",
        "edge_length_drift_max 0.04 > 0.03",
        "flat_overlaps 2 != 0",
        "crease_deviation_max nan > 0.005",
        "design_coverage_max cannot be judged (no design curves, no target surface or a planar design)",
        "fold_angle_error_max cannot be judged (no design curves, no target surface or a planar design)",
    ]
    assert len(metrics.check_limits({}, "exact")) == len(metrics.LIMITS["exact"])  # nothing to judge: nothing passes
    with pytest.raises(InputError, match="unknown mode"):
        metrics.check_limits(report, "magic")


# --------------------------------------------------------------------------- rigid motions


@settings(max_examples=25, deadline=None)
@given(
    quaternion=st.tuples(*[st.floats(-1, 1) for _ in range(4)]).filter(lambda q: np.linalg.norm(q) > 0.1),
    shift=st.tuples(*[st.floats(-100, 100) for _ in range(3)]),
)
def test_metrics_are_invariant_under_rigid_motion(quaternion, shift):
    folded, flat, faces, _ = reflected_fold()
    moved = folded @ rotation(quaternion).T + np.asarray(shift)
    edges, edge_faces = topology.edges_from_faces(faces)
    angles = metrics.fold_angles(folded, faces, edges, edge_faces)
    assert np.allclose(metrics.fold_angles(moved, faces, edges, edge_faces), angles, atol=1e-9)
    assert np.allclose(metrics.corner_angle_sums(moved, faces), metrics.corner_angle_sums(folded, faces), atol=1e-12)
    assert metrics.face_planarity(moved, faces).max() < 1e-12
    assert metrics.edge_length_drift(moved, flat, edges).max() < 1e-12
    saddle = np.array([[1, 1, 0.3], [-1, 1, -0.3], [-1, -1, 0.3], [1, -1, -0.3]]) @ rotation(quaternion).T
    assert metrics.face_planarity(saddle + shift, np.array([[0, 1, 2, 3]]))[0] == pytest.approx(0.3 / math.sqrt(8))
