"""Rhino geometry to and from arrays and exchange objects (``compas_curvefold.grasshopper.exchange``), on rhino3dm."""

import importlib
import json
import sys
import types

import numpy as np
import pytest
import rhino3dm
from hypothesis import given
from hypothesis import settings
from hypothesis import strategies as st

from compas_curvefold import pipeline
from compas_curvefold.errors import InputError
from compas_curvefold.geometry import nurbs
from compas_curvefold.geometry.curves import CreaseCurve
from compas_curvefold.geometry.pattern import flow_along_surface
from compas_curvefold.geometry.pattern import parallel_waves
from compas_curvefold.geometry.surfaces import HyparSurface
from compas_curvefold.geometry.surfaces import cylinder
from compas_curvefold.grasshopper import exchange as cv
from compas_curvefold.io.rhino.convert import curve_data
from compas_curvefold.io.rhino.convert import curve_to_rhino
from compas_curvefold.io.rhino.convert import surface_to_rhino
from compas_curvefold.kangaroo.develop import DevelopSettings
from compas_curvefold.kangaroo.unfold import UnfoldSettings
from compas_curvefold.mesh.strip import strip_mesh
from compas_curvefold.mesh.strip import strip_topology
from compas_curvefold.metrics.measures import edge_length_drift

fold_module = importlib.import_module("compas_curvefold.pipeline.fold")
fold = fold_module.fold

G = rhino3dm


def circle():
    return rhino3dm.Circle(rhino3dm.Point3d(1, 2, 3), 2.0).ToNurbsCurve()


# --------------------------------------------------------------------------- reading Rhino geometry


def test_geometry_module_prefers_rhino_geometry(monkeypatch):
    assert cv.geometry_module(rhino3dm) is rhino3dm
    monkeypatch.delitem(sys.modules, "Rhino", raising=False)
    monkeypatch.delitem(sys.modules, "Rhino.Geometry", raising=False)
    assert cv.geometry_module() is rhino3dm
    stand_in = types.ModuleType("Rhino.Geometry")
    rhino = types.ModuleType("Rhino")
    rhino.Geometry = stand_in
    monkeypatch.setitem(sys.modules, "Rhino", rhino)
    monkeypatch.setitem(sys.modules, "Rhino.Geometry", stand_in)
    assert cv.geometry_module() is stand_in


@pytest.mark.parametrize(
    "curve",
    [
        circle(),
        curve_to_rhino(nurbs.interpolate_curve(np.array([[0, 0, 0], [1, 2, 0], [3, 1, 1], [4, 4, 2.0]])), rhino3dm),
        rhino3dm.LineCurve(rhino3dm.Point3d(0, 0, 0), rhino3dm.Point3d(3, 4, 0)),
    ],
    ids=["rational circle", "cubic", "line"],
)
def test_curve_data_reads_what_nurbs_reads(curve):
    data, reference = cv.curve_data(curve), curve_data(curve)
    assert data.degree == reference.degree and data.periodic == reference.periodic
    for name in ("control_points", "weights", "knots"):
        assert np.array_equal(getattr(data, name), getattr(reference, name)), name


def test_curve_points_of_a_polyline_are_its_vertices():
    points = np.array([[0.1234567890123, 0, 0], [1, 0.5, 0], [2, 0, 1.0]])
    assert np.array_equal(cv.curve_points(cv.polyline_to_rhino(points, G)), points)


def test_curve_points_of_a_nurbs_curve_lie_on_it_and_close():
    curve = circle()
    points = cv.curve_points(curve)
    assert len(points) >= 64
    assert np.allclose(np.linalg.norm(points - [1, 2, 3], axis=1), 2.0, atol=1e-6)
    assert np.array_equal(points[0], points[-1])
    (crease,) = cv.crease_curves([curve])
    assert crease.closed and crease.name == "crease 0"


def test_non_curves_are_input_errors():
    with pytest.raises(InputError, match="Point3d, not a curve"):
        cv.crease_curves([rhino3dm.Point3d(0, 0, 0)])
    with pytest.raises(InputError, match="no crease curves"):
        cv.crease_curves(None)


@pytest.mark.parametrize("target", [HyparSurface(2.0, 0.3), cylinder(1.0, 0.8)], ids=["hypar", "rational cylinder"])
def test_surfaces_round_trip_through_rhino(target):
    data = target.to_nurbs()
    surface = cv.surface_to_rhino(data, G)
    assert surface.Encode() == surface_to_rhino(data, rhino3dm).Encode()
    for geometry in (surface, rhino3dm.Brep.CreateFromSurface(surface)):
        back = cv.surface_data(geometry)
        assert np.allclose(back.control_points, data.control_points, rtol=0, atol=1e-15)
        assert np.allclose(back.weights, data.weights, rtol=0, atol=1e-15)
        assert np.array_equal(back.knots_u, data.knots_u) and np.array_equal(back.knots_v, data.knots_v)
    uv = np.random.default_rng(1).random((50, 2))
    assert np.allclose(cv.target_surface(surface).points(uv), target.points(uv), atol=1e-12)


def test_a_flipped_brep_face_keeps_rhinos_normal():
    surface = cv.surface_to_rhino(HyparSurface(1.0, 0.2).to_nurbs(), G)
    brep = rhino3dm.Brep.CreateFromSurface(surface)
    brep.Flip()
    target = cv.target_surface(brep)
    uv = np.array([[0.3, 0.6]])
    flat_normal = cv.target_surface(surface).normals(uv)
    flipped = target.normals(target.closest_uv(cv.target_surface(surface).points(uv)))
    assert np.allclose(flipped, -flat_normal, atol=1e-9)


def test_surface_errors():
    box = rhino3dm.Brep.CreateFromBox(
        rhino3dm.Box(rhino3dm.BoundingBox(rhino3dm.Point3d(0, 0, 0), rhino3dm.Point3d(1, 1, 1)))
    )
    with pytest.raises(InputError, match="Brep with 6 faces"):
        cv.surface_data(box)
    with pytest.raises(InputError, match="not a surface"):
        cv.surface_data(rhino3dm.Mesh())
    with pytest.raises(InputError, match="no surface"):
        cv.target_surface(None)
    hypar = HyparSurface()
    assert cv.target_surface(hypar) is hypar


def test_rectangle_bounds():
    assert cv.rectangle_bounds(None) == cv.UNIT_RECTANGLE
    assert cv.rectangle_bounds([0, 1, 4, 3]) == (0, 1, 4, 3)
    assert cv.rectangle_bounds(cv.rectangle_to_rhino((2, 1, 6, 3), G)) == (2, 1, 6, 3)
    with pytest.raises(InputError, match="no area"):
        cv.rectangle_bounds([0, 0, 0, 1])
    with pytest.raises(InputError, match="3 numbers"):
        cv.rectangle_bounds([0, 0, 1])


def test_pattern_from_curves():
    waves = parallel_waves(count=3)
    pattern = cv.pattern_from_curves([cv.polyline_to_rhino(c, G) for c in waves.curves], [0, 0, 1, 1])
    assert not pattern.closed and pattern.rectangle == (0, 0, 1, 1)
    assert all(np.array_equal(a, b) for a, b in zip(pattern.curves, waves.curves))
    with pytest.raises(InputError, match="mixes open and closed"):
        cv.pattern_from_curves([cv.polyline_to_rhino(waves.curves[0], G), circle()])


# --------------------------------------------------------------------------- meshes and strips


def test_mesh_round_trip_is_float32_with_colours():
    rng = np.random.default_rng(2)
    vertices, faces = rng.random((6, 3)), np.array([[0, 1, 2, 3], [2, 3, 4, 5]])
    mesh = cv.mesh_to_rhino(vertices, faces, G, colours=[[255, 0, 0]] * 6)
    back, back_faces = cv.mesh_arrays(mesh)
    assert np.array_equal(back_faces, faces)
    assert np.allclose(back, vertices, rtol=1e-7, atol=0) and np.array_equal(back, vertices.astype(np.float32))
    assert len(mesh.VertexColors) == 6


@settings(max_examples=40, deadline=None)
@given(st.integers(2, 7), st.integers(3, 15), st.booleans())
def test_strip_shape_is_found_from_the_counts(n_curves, divisions, closed):
    faces = strip_topology(n_curves, divisions, closed)[0]
    n_per_curve = divisions if closed else divisions + 1
    strip = cv.strip_from_arrays(np.zeros((n_curves * n_per_curve, 3)), faces)
    assert (strip.n_curves, strip.n_per_curve, strip.closed) == (n_curves, n_per_curve, closed)
    with pytest.raises(InputError, match="not a strip mesh"):
        cv.strip_from_arrays(np.zeros((n_curves * n_per_curve, 3)), faces[::-1])


def test_compas_strip_meshes_keep_exact_coordinates_and_attributes():
    curves = flow_along_surface(parallel_waves(count=3), HyparSurface())
    folded = cv.develop_strips(curves, 6, "kangaroo", DevelopSettings(iterations=5))
    strip, attributes = cv.strip_from_compas(folded)
    assert (attributes["mode"], attributes["divisions"], attributes["develop"]["iterations"]) == ("kangaroo", 6, 5)
    assert len(attributes["design_curves"]) == 3 and attributes["flat_layout"] is None
    again, _ = cv.strip_from_compas(cv.strip_to_compas(strip))
    assert np.array_equal(again.vertices, strip.vertices) and np.array_equal(again.edges, strip.edges)
    with pytest.raises(InputError, match="not a curved-folding strip mesh"):
        cv.strip_from_compas(None)


def test_result_from_strips_refuses_different_grids():
    curves = flow_along_surface(parallel_waves(count=3), HyparSurface())
    small = cv.develop_strips(curves, 4, "kangaroo", DevelopSettings(iterations=2))
    large = cv.develop_strips(curves, 5, "kangaroo", DevelopSettings(iterations=2))
    flat = cv.unfold_strips(large, None, UnfoldSettings(max_iterations=10))
    with pytest.raises(InputError, match="different strip grids"):
        cv.result_from_strips(small, flat)


def test_unknown_modes_are_input_errors():
    curves = flow_along_surface(parallel_waves(count=3), HyparSurface())
    with pytest.raises(InputError, match="unknown mode 'paper'"):
        cv.develop_strips(curves, 4, "paper")


def developable_strip():
    """The untouched strip mesh between arcs of a cylinder at constant y: its quads are planar rectangles."""
    angle = np.linspace(-0.6, 0.6, 200)
    arcs = [CreaseCurve(np.column_stack([np.sin(angle), np.full_like(angle, y), np.cos(angle)])) for y in (0, 0.3, 0.7)]
    return cv.strip_to_compas(strip_mesh(arcs, 8), design_curves=[a.points for a in arcs], mode="kangaroo")


def test_other_modes_lay_the_faces_out_or_keep_the_fold_layout(monkeypatch):
    monkeypatch.setattr(fold_module, "MODES", tuple(fold_module.MODES) + ("layout",))
    folded = developable_strip()
    flat = cv.unfold_strips(folded, "layout")
    strip, attributes = cv.strip_from_compas(flat)
    assert attributes["unfold_mode"] == "layout" and attributes["unfold"]["iterations"] == 0
    folded_strip, _ = cv.strip_from_compas(folded)
    assert edge_length_drift(folded_strip.vertices, strip.vertices[:, :2], strip.edges).max() < 1e-12
    assert np.all(strip.vertices[:, 2] == 0.0)
    layout = np.random.default_rng(3).random((len(strip.vertices), 2))
    folded.attributes["flat_layout"] = layout.tolist()
    kept, _ = cv.strip_from_compas(cv.unfold_strips(folded, "layout"))
    assert np.array_equal(kept.vertices[:, :2], layout)


@pytest.mark.skipif("exact" not in pipeline.MODES, reason="exact mode is not in pipeline.MODES")
def test_exact_mode_goes_through_the_pipeline():
    model = pipeline.model_from_pattern(HyparSurface(1.0, 0.1), parallel_waves(count=3, amplitude=0.02))
    expected = fold(model, 6, "exact")
    folded = cv.develop_strips(model.curves, 6, "exact", surface=model.surface)
    result = cv.result_from_strips(folded, cv.unfold_strips(folded))
    assert np.array_equal(result.folded, expected.folded) and np.array_equal(result.flat, expected.flat)
    for key in ("planarity_max", "angle_defect_max", "edge_length_drift_max", "crease_deviation_max", "iterations"):
        assert result.report[key] == expected.report[key], key
    assert result.report["crease_report"] == json.loads(cv.json_text(expected.report["crease_report"]))
    assert result.report["converged"] == expected.report["converged"]


# --------------------------------------------------------------------------- small helpers


def test_pattern_lines_follow_the_flat_pattern():
    curves = flow_along_surface(parallel_waves(count=3), HyparSurface())
    folded = cv.develop_strips(curves, 8, "kangaroo", DevelopSettings(iterations=20))
    flat = cv.unfold_strips(folded, None, UnfoldSettings(max_iterations=10))
    strip, _ = cv.strip_from_compas(folded)
    result = cv.fold_result(strip, cv.strip_from_compas(flat)[0].vertices)
    mountain, valley, boundary = cv.pattern_lines(result, G)
    assert sum(c.PointCount - 1 for c in mountain + valley) == 8
    assert len(boundary) == 1 and boundary[0].PointCount == 2 * (8 + 2) + 1
    corner = boundary[0].Point(0)
    assert corner.Z == 0.0 and np.min(np.linalg.norm(result.flat - [corner.X, corner.Y], axis=1)) == 0.0


def test_deviation_colours_run_from_pale_yellow_to_dark_red():
    colours = cv.deviation_colours([0.0, 0.5, 2.0])
    assert colours[0].tolist() == [255, 255, 204] and colours[2].tolist() == [128, 0, 38]
    assert 128 < colours[1][0] < 255
    assert cv.deviation_colours([0.0, 0.0]).tolist() == [[255, 255, 204]] * 2


def test_json_text_is_strict_json():
    text = cv.json_text({"a": np.float64(1.5), "b": np.array([1, 2]), "c": float("nan"), "d": [np.inf, np.int64(3)]})
    assert json.loads(text) == {"a": 1.5, "b": [1, 2], "c": None, "d": [None, 3]}
    assert "NaN" not in text and "Infinity" not in text


def test_from_inputs_keeps_defaults_for_unconnected_inputs():
    made = cv.from_inputs(DevelopSettings, iterations=7, anchor=None)
    assert made.iterations == 7 and made.anchor == DevelopSettings().anchor
