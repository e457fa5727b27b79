"""The foldability check: curvatures against analytic values, spans that cannot fold, pinches, the known fold."""

import json
import time

import numpy as np
import pytest

from compas_curvefold.cli.check import verdict
from compas_curvefold.geometry.curves import CreaseCurve
from compas_curvefold.geometry.foldability import check_design
from compas_curvefold.geometry.foldability import curvedness
from compas_curvefold.geometry.surfaces import HyparSurface
from compas_curvefold.geometry.surfaces import cylinder
from compas_curvefold.pipeline.cases import case_model


class Sphere:
    """Analytic sphere of radius ``radius`` about the origin; u = polar angle, v = azimuth."""

    domain = ((0.0, np.pi), (-np.pi, np.pi))

    def __init__(self, radius):
        self.radius = radius

    def points(self, uv):
        uv = np.asarray(uv, dtype=float).reshape(-1, 2)
        return self.radius * self.normals(uv)

    def normals(self, uv):
        uv = np.asarray(uv, dtype=float).reshape(-1, 2)
        t, p = uv[:, 0], uv[:, 1]
        return np.column_stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)])

    def closest_uv(self, points):
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        r = np.linalg.norm(points, axis=1)
        return np.column_stack([np.arccos(points[:, 2] / r), np.arctan2(points[:, 1], points[:, 0])])


def _latitudes(radius, polar_degrees, count=2049):
    p = np.linspace(0.0, 2 * np.pi, count)
    curves = []
    for t in np.radians(polar_degrees):
        pts = radius * np.column_stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.full_like(p, np.cos(t))])
        pts[-1] = pts[0]
        curves.append(CreaseCurve(pts, closed=True, name=f"latitude {np.degrees(t):.0f}"))
    return curves


def test_circle_of_latitude_on_a_sphere_matches_the_analytic_curvatures():
    radius, polar = 2.0, 60.0
    report = check_design(_latitudes(radius, [70.0, polar, 50.0]), Sphere(radius))
    (crease,) = report.creases
    theta = np.radians(polar)
    assert np.allclose(crease.kappa, 1.0 / (radius * np.sin(theta)), rtol=1e-4)
    assert np.allclose(np.abs(crease.kappa_n), 1.0 / radius, rtol=1e-4)
    assert np.allclose(np.abs(crease.kappa_g), 1.0 / (radius * np.tan(theta)), rtol=1e-4)
    # tan(phi / 2) = |k_n| / |k_g| = tan(theta): the fold asked is twice the polar angle.
    assert np.allclose(crease.fold, 2.0 * polar, atol=1e-3)
    assert not crease.unfoldable and not crease.sense_changes


def test_a_geodesic_helix_on_a_cylinder_has_no_geodesic_curvature_and_cannot_fold():
    radius, pitch = 0.8, 0.3
    surface = cylinder(size=1.0, radius=radius)
    centre = -radius * np.cos(np.arcsin(0.5 / radius))
    t = np.linspace(-0.6, 0.6, 2049)
    curves = [
        CreaseCurve(np.column_stack([radius * np.sin(t), pitch * t + y, centre + radius * np.cos(t)]))
        for y in (-0.2, 0.0, 0.2)
    ]
    report = check_design(curves, surface)
    (crease,) = report.creases
    kappa = radius / (radius**2 + pitch**2)
    inner = slice(5, -5)  # the quintic spline's end conditions cost accuracy at the ends
    assert np.allclose(crease.kappa[inner], kappa, rtol=1e-4)
    assert np.allclose(np.abs(crease.kappa_n[inner]), kappa, rtol=1e-4)
    assert np.max(np.abs(crease.kappa_g[inner])) < 1e-4 * kappa
    assert crease.fold_min > 179.0
    assert len(crease.unfoldable) == 1 and crease.unfoldable[0].start == 0.0 and crease.unfoldable[0].end == 1.0
    assert any("crease 1" in line for line in report.advice)


def test_a_plane_curve_on_a_plane_asks_for_no_fold():
    plane = HyparSurface(size=2.0, height=0.0)
    t = np.linspace(0.2, 2.0, 2049)
    zero = np.zeros_like(t)
    curves = [CreaseCurve(np.column_stack([r * np.cos(t), r * np.sin(t) - 0.5, zero])) for r in (0.5, 0.7, 0.9)]
    report = check_design(curves, plane)
    (crease,) = report.creases
    assert np.allclose(crease.kappa_n, 0.0, atol=1e-9)
    assert np.allclose(crease.kappa_g, 1.0 / 0.7, rtol=1e-4) or np.allclose(crease.kappa_g, -1.0 / 0.7, rtol=1e-4)
    assert crease.fold_max < 1e-6
    assert crease.sense == "F"
    # In the plane the strips are flat and their rulings need no fold either.
    assert crease.in_place_share == 1.0 and crease.in_place_max < 1e-6
    assert report.foldable and not report.advice


def test_waves_on_a_saddle_report_their_inflections():
    report = check_design(case_model("saddle-waves").curves, case_model("saddle-waves").surface)
    assert not report.foldable
    for crease in report.creases:
        spans = [s for s in crease.unfoldable if s.note == "inflection"]
        assert spans, crease.index
        # one period: inflections at 0, 1/2 and 1 of the length
        assert any(s.start <= 0.5 <= s.end for s in spans)
        assert all(s.worst > 150.0 for s in spans)
        assert any(f"crease {crease.index} inflects at" in line for line in report.advice)


def test_arcs_on_the_hypar_report_no_span_that_cannot_fold():
    model = case_model("hypar-arcs")
    report = check_design(model.curves, model.surface)
    assert report.foldable
    for crease in report.creases:
        assert not crease.unfoldable
        assert 5.0 < crease.fold_median < 25.0
        # the arcs' middles run along the hypar's asymptotic direction, where k_n changes sign
        assert [round(s.start, 1) for s in crease.sense_changes] == [0.5]
    assert not any(s.pinches or s.crossings for s in report.strips)


def _converging(start):
    """Three straight creases on a plane; the second starts ``start`` above the first and runs away from it."""
    x = np.linspace(-0.8, 0.8, 513)
    zero = np.zeros_like(x)
    return [
        CreaseCurve(np.column_stack([x, zero - 0.5, zero])),
        CreaseCurve(np.column_stack([x, -0.5 + start + 0.2 * (x + 0.8), zero])),
        CreaseCurve(np.column_stack([x, 0.4 + 0.2 * (x + 0.8), zero])),
    ]


def test_converging_creases_narrow_a_strip_without_stopping_the_fold():
    report = check_design(_converging(0.05), HyparSurface(size=2.0, height=0.0))
    (strip,) = [s for s in report.strips if s.narrows]
    assert 0.05 < strip.gap_ratio < 0.5 and not strip.pinches
    ends = {strip.narrows[0].start, strip.narrows[0].end}
    assert 0.0 in ends or 1.0 in ends  # where the creases converge
    assert report.foldable  # a tapered strip folds (the generated pleat layouts taper to a tenth)
    assert not any(s.crossings for s in report.strips)
    assert any("a fold may pinch the strip" in line for line in report.advice)


def test_creases_that_all_but_touch_pinch():
    report = check_design(_converging(0.003), HyparSurface(size=2.0, height=0.0))
    (strip,) = [s for s in report.strips if s.pinches]
    assert strip.gap_ratio < 0.05
    assert not report.foldable
    assert verdict(report.as_dict()) == f"not foldable: strips {strip.first}-{strip.first + 1} pinch"
    assert any("the strip pinches; spread them apart" in line for line in report.advice)


def test_the_known_exact_fold_is_recovered_in_place():
    from compas_curvefold.pipeline.cases import _reflected_pleat

    built = _reflected_pleat()
    model = case_model("reflected-pleat")
    report = check_design(model.curves, model.surface)
    assert report.foldable_in_place and report.alternates
    for crease, designed, exact in zip(report.creases, built.designed, built.fold_angles[1:-1]):
        assert crease.in_place_share > 0.9
        assert crease.kg_mismatch_max < 1e-3
        assert crease.in_place_sense == ("V" if designed > 0 else "M")
        assert crease.in_place_min == pytest.approx(abs(designed), abs=0.2)
        assert crease.in_place_max == pytest.approx(np.abs(exact).max(), abs=0.5)


@pytest.mark.parametrize("name", ["hypar-waves", "hypar-arcs", "hypar-rings", "reflected-pleat", "freeform-arcs"])
def test_the_check_runs_under_a_second(name):
    model = case_model(name)
    clock = time.perf_counter()
    report = check_design(model.curves, model.surface)
    assert time.perf_counter() - clock < 1.0
    assert report.seconds < 1.0


def test_the_report_is_plain_data_and_reads():
    model = case_model("hypar-waves")
    report = check_design(model.curves, model.surface)
    data = json.loads(json.dumps(report.as_dict()))
    assert data["foldable"] is False and len(data["creases"]) == 5 and len(data["strips"]) == 6
    assert data["creases"][0]["unfoldable"][0]["note"] in ("inflection", "steep")
    lines = report.lines()
    assert lines[0].startswith("foldability: 5 interior creases")
    assert all(isinstance(line, str) for line in lines)


def test_curvedness_of_a_plane_and_of_a_tilted_circle():
    t = np.linspace(0, 2 * np.pi, 256, endpoint=False)
    circle = np.column_stack([np.cos(t), np.sin(t), 0.3 * np.cos(t)])
    assert curvedness([circle]) < 1e-12
    bent = np.column_stack([np.cos(t), np.sin(t), 0.3 * np.cos(2 * t)])
    assert curvedness([bent]) == pytest.approx(0.3 / np.linalg.norm([2.0, 2.0, 0.6]), rel=1e-6)


def test_a_strip_pinches_where_the_harness_calls_a_ruling_pinched():
    import inspect

    from compas_curvefold.metrics.limits import LIMITS

    default = inspect.signature(check_design).parameters["pinch_ratio"].default
    assert LIMITS["exact"]["ruling_min_ratio"] == (">=", default)
