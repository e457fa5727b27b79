"""NURBS evaluation checked against rhino3dm (an independent evaluator), geometry and finite differences.

rhino3dm convention, checked below: ``NurbsCurve.Points[i]`` and
``NurbsSurface.Points[(i, j)]`` / ``Points.GetControlPoint(i, j)`` are
homogeneous Point4d (x*w, y*w, z*w, w); ``NurbsSurface.Points.GetPoint(i, j)``
is the Euclidean point.
"""

import numpy as np
import pytest
import rhino3dm
from hypothesis import example
from hypothesis import given
from hypothesis import settings
from hypothesis import strategies as st

from compas_curvefold.errors import InputError
from compas_curvefold.geometry.nurbs import NurbsCurve
from compas_curvefold.geometry.nurbs import NurbsCurveData
from compas_curvefold.geometry.nurbs import NurbsSurface
from compas_curvefold.geometry.nurbs import NurbsSurfaceData
from compas_curvefold.geometry.nurbs import interpolate_curve
from compas_curvefold.geometry.nurbs import interpolate_surface
from compas_curvefold.io.rhino.convert import curve_data as rhino_curve_data
from compas_curvefold.io.rhino.convert import curve_to_rhino
from compas_curvefold.io.rhino.convert import surface_data
from compas_curvefold.io.rhino.convert import surface_to_rhino

# --------------------------------------------------------------------------
# rhino3dm builders (independent of the code under test)
# --------------------------------------------------------------------------


def xyz(p):
    return [p.X, p.Y, p.Z]


def rhino_curve(rng, degree, count, rational, periodic):
    """A random rhino3dm NurbsCurve, set point by point (homogeneous Point4d) and knot by knot."""
    if periodic:
        free = max(count - degree, degree + 1)
        count = free + degree
        points = rng.uniform(-1, 1, (free, 3))
        weights = rng.uniform(0.5, 2.0, free) if rational else np.ones(free)
        points, weights = np.concatenate([points, points[:degree]]), np.concatenate([weights, weights[:degree]])
        knots = 2.0 + 0.7 * (np.arange(count + degree - 1) - (degree - 1))
    else:
        points = rng.uniform(-1, 1, (count, 3))
        weights = rng.uniform(0.5, 2.0, count) if rational else np.ones(count)
        interior = np.sort(rng.uniform(2.0, 5.0, count - degree - 1))
        knots = np.concatenate([np.full(degree, 2.0), interior, np.full(degree, 5.0)])
    curve = rhino3dm.NurbsCurve(3, rational, degree + 1, count)
    for i in range(count):
        x, y, z = points[i] * weights[i]
        curve.Points[i] = rhino3dm.Point4d(x, y, z, weights[i])
    for i, knot in enumerate(knots):
        curve.Knots[i] = knot
    assert curve.IsValid and bool(curve.IsPeriodic) == periodic
    return curve


def rhino_surface(rng, degrees, counts, rational):
    """A random smooth rhino3dm NurbsSurface over [0, 2] x [1, 2]: a height field with jittered net, random weights."""
    (pu, pv), (nu, nv) = degrees, counts
    u, v = np.meshgrid(np.linspace(0, 1, nu), np.linspace(0, 1, nv), indexing="ij")
    net = np.stack([u + rng.uniform(-0.03, 0.03, u.shape), v, 0.3 * rng.uniform(-1, 1, u.shape)], axis=-1)
    weights = rng.uniform(0.6, 1.6, (nu, nv)) if rational else np.ones((nu, nv))
    surface = rhino3dm.NurbsSurface.Create(3, rational, pu + 1, pv + 1, nu, nv)
    for i in range(nu):
        for j in range(nv):
            x, y, z = net[i, j] * weights[i, j]
            surface.Points[(i, j)] = rhino3dm.Point4d(x, y, z, weights[i, j])
    knots_u = np.concatenate([np.zeros(pu), np.sort(rng.uniform(0, 2, nu - pu - 1)), np.full(pu, 2.0)])
    knots_v = np.concatenate([np.ones(pv), np.sort(rng.uniform(1, 2, nv - pv - 1)), np.full(pv, 2.0)])
    for i, knot in enumerate(knots_u):
        surface.KnotsU[i] = knot
    for i, knot in enumerate(knots_v):
        surface.KnotsV[i] = knot
    assert surface.IsValid
    return surface


def random_uv(rng, domain, m, margin=0.0):
    (u0, u1), (v0, v1) = domain
    du, dv = margin * (u1 - u0), margin * (v1 - v0)
    return np.column_stack([rng.uniform(u0 + du, u1 - du, m), rng.uniform(v0 + dv, v1 - dv, m)])


def arc_data(radius, angle):
    """Rational quadratic circular arc of opening ``angle`` < pi in the xy-plane (textbook construction)."""
    half = 0.5 * angle
    points = radius * np.array(
        [[np.cos(-half), np.sin(-half), 0], [1 / np.cos(half), 0, 0], [np.cos(half), np.sin(half), 0]]
    )
    return NurbsCurveData(2, points, np.array([1.0, np.cos(half), 1.0]), np.array([0.0, 0.0, 1.0, 1.0]))


CURVE_CASES = [
    (degree, count, rational, periodic)
    for degree, count in [(1, 4), (2, 6), (3, 7), (5, 9)]
    for rational in (False, True)
    for periodic in (False, True)
    if degree > 1 or not periodic  # OpenNURBS calls no degree-1 curve periodic
]


# --------------------------------------------------------------------------
# Curves against rhino3dm
# --------------------------------------------------------------------------


@pytest.mark.parametrize("degree,count,rational,periodic", CURVE_CASES)
def test_curve_points_and_derivatives_match_rhino3dm(degree, count, rational, periodic):
    rng = np.random.default_rng(degree * 100 + count + 10 * rational + 1000 * periodic)
    rc = rhino_curve(rng, degree, count, rational, periodic)
    curve = NurbsCurve(rhino_curve_data(rc))
    assert curve.domain == pytest.approx((rc.Domain.T0, rc.Domain.T1), abs=1e-15)
    t = np.concatenate([np.linspace(*curve.domain, 41), rng.uniform(*curve.domain, 40)])
    expected_points = np.array([xyz(rc.PointAt(x)) for x in t])
    expected_first = np.array([xyz(rc.DerivativeAt(x, 1)[1]) for x in t])
    derivatives = curve.derivatives(t, order=2)
    np.testing.assert_allclose(curve.points(t), expected_points, rtol=0, atol=1e-10)
    np.testing.assert_allclose(derivatives[0], expected_points, rtol=0, atol=1e-10)
    np.testing.assert_allclose(derivatives[1], expected_first, rtol=0, atol=1e-8)
    if degree >= 2:  # rhino3dm's second derivative at interior parameters (not at knots of a C1 quadratic)
        inside = rng.uniform(*curve.domain, 20)
        expected_second = np.array([xyz(rc.DerivativeAt(x, 2)[2]) for x in inside])
        scale = np.abs(expected_second).max()
        np.testing.assert_allclose(curve.derivatives(inside, 2)[2], expected_second, rtol=0, atol=1e-8 * scale)
    assert curve.is_closed == bool(rc.IsClosed)


def test_rhino3dm_point4d_is_homogeneous_and_conversion_is_euclidean():
    circle = rhino3dm.NurbsCurve.CreateFromCircle(rhino3dm.Circle(2.0))
    corner = circle.Points[1]  # 45-degree corner of the control square, weight sqrt(2)/2
    assert corner.W == pytest.approx(np.sqrt(0.5))
    assert [corner.X, corner.Y] == pytest.approx([2.0 * corner.W, 2.0 * corner.W])
    data = rhino_curve_data(circle)
    np.testing.assert_allclose(data.control_points[1], [2.0, 2.0, 0.0], atol=1e-14)
    np.testing.assert_allclose(data.weights[1], np.sqrt(0.5), atol=1e-15)
    radius = np.linalg.norm(NurbsCurve(data).points(np.linspace(*NurbsCurve(data).domain, 101)), axis=1)
    np.testing.assert_allclose(radius, 2.0, atol=1e-14)

    surface = rhino3dm.NurbsSurface.Create(3, True, 2, 2, 2, 2)
    surface.Points[(1, 1)] = rhino3dm.Point4d(1.0, 2.0, 3.0, 0.5)
    assert xyz(surface.Points.GetPoint(1, 1)) == pytest.approx([2.0, 4.0, 6.0])
    assert xyz(surface.Points.GetControlPoint(1, 1)) == pytest.approx([1.0, 2.0, 3.0])


def test_curve_with_non_nurbs_rhino_types():
    line = rhino3dm.LineCurve(rhino3dm.Point3d(0, 0, 0), rhino3dm.Point3d(3, 4, 0))
    curve = NurbsCurve(rhino_curve_data(line))
    assert curve.length() == pytest.approx(5.0, rel=1e-14)
    with pytest.raises(InputError):
        rhino_curve_data(object())


# --------------------------------------------------------------------------
# Surfaces against rhino3dm
# --------------------------------------------------------------------------

SURFACE_CASES = [((3, 3), (7, 6), True), ((3, 2), (5, 6), False), ((2, 1), (4, 3), True), ((1, 3), (2, 5), False)]


@pytest.mark.parametrize("degrees,counts,rational", SURFACE_CASES)
def test_surface_points_normals_derivatives_match_rhino3dm(degrees, counts, rational):
    rng = np.random.default_rng(sum(degrees) * 10 + sum(counts) + rational)
    rs = rhino_surface(rng, degrees, counts, rational)
    surface = NurbsSurface(surface_data(rs))
    domains = ((rs.Domain(0).T0, rs.Domain(0).T1), (rs.Domain(1).T0, rs.Domain(1).T1))
    assert surface.domain == domains
    corners = np.array([[a, b] for a in domains[0] for b in domains[1]])
    uv = np.concatenate([corners, random_uv(rng, surface.domain, 60)])
    np.testing.assert_allclose(surface.points(uv), [xyz(rs.PointAt(u, v)) for u, v in uv], rtol=0, atol=1e-10)
    np.testing.assert_allclose(surface.normals(uv), [xyz(rs.NormalAt(u, v)) for u, v in uv], rtol=0, atol=1e-9)
    # first derivatives from rhino3dm iso-curves: IsoCurve(0, v) runs along u, IsoCurve(1, u) along v
    s, su, sv = surface.derivatives(uv[4:20], order=1)
    expected_su = [xyz(rs.IsoCurve(0, v).DerivativeAt(u, 1)[1]) for u, v in uv[4:20]]
    expected_sv = [xyz(rs.IsoCurve(1, u).DerivativeAt(v, 1)[1]) for u, v in uv[4:20]]
    np.testing.assert_allclose(su, expected_su, rtol=0, atol=1e-8)
    np.testing.assert_allclose(sv, expected_sv, rtol=0, atol=1e-8)


@pytest.mark.parametrize("degrees,counts,rational", SURFACE_CASES[:2])
def test_surface_second_derivatives_match_central_differences(degrees, counts, rational):
    rng = np.random.default_rng(7)
    surface = NurbsSurface(surface_data(rhino_surface(rng, degrees, counts, rational)))
    uv = random_uv(rng, surface.domain, 30, margin=0.05)
    h = 1e-5
    s, su, sv, suu, suv, svv = surface.derivatives(uv, order=2)
    eu, ev = np.array([h, 0.0]), np.array([0.0, h])
    np.testing.assert_allclose(su, (surface.points(uv + eu) - surface.points(uv - eu)) / (2 * h), atol=1e-7)
    np.testing.assert_allclose(sv, (surface.points(uv + ev) - surface.points(uv - ev)) / (2 * h), atol=1e-7)
    first_u = surface.derivatives(uv + eu)[1:], surface.derivatives(uv - eu)[1:]
    first_v = surface.derivatives(uv + ev)[1:], surface.derivatives(uv - ev)[1:]
    np.testing.assert_allclose(suu, (first_u[0][0] - first_u[1][0]) / (2 * h), atol=1e-5)
    np.testing.assert_allclose(suv, (first_u[0][1] - first_u[1][1]) / (2 * h), atol=1e-5)
    np.testing.assert_allclose(suv, (first_v[0][0] - first_v[1][0]) / (2 * h), atol=1e-5)
    np.testing.assert_allclose(svv, (first_v[0][1] - first_v[1][1]) / (2 * h), atol=1e-5)
    assert np.abs(suv).max() > 1e-3  # the mixed term is really exercised


@pytest.mark.parametrize("degree,count,rational,periodic", [(3, 7, True, False), (2, 6, True, True)])
def test_curve_derivatives_match_central_differences(degree, count, rational, periodic):
    rng = np.random.default_rng(3)
    curve = NurbsCurve(rhino_curve_data(rhino_curve(rng, degree, count, rational, periodic)))
    t0, t1 = curve.domain
    knots = np.unique(curve.data.knots)
    t = rng.uniform(t0 + 0.01, t1 - 0.01, 40)
    t = t[np.min(np.abs(t[:, None] - knots[None]), axis=1) > 1e-3]  # keep away from knots (C^(p-1) there)
    h = 1e-5
    d = curve.derivatives(t, order=3)
    for k in range(1, 4 if degree >= 3 else 3):
        fd = (curve.derivatives(t + h, k - 1)[k - 1] - curve.derivatives(t - h, k - 1)[k - 1]) / (2 * h)
        np.testing.assert_allclose(d[k], fd, atol=1e-5 * max(1.0, np.abs(d[k]).max()))


# --------------------------------------------------------------------------
# Closest point
# --------------------------------------------------------------------------


@pytest.mark.parametrize(
    "degrees,counts,rational", [((3, 3), (7, 6), True), ((3, 2), (5, 6), False), ((2, 2), (4, 5), True)]
)
def test_closest_uv_recovers_points_offset_along_the_normal(degrees, counts, rational):
    rng = np.random.default_rng(11)
    surface = NurbsSurface(surface_data(rhino_surface(rng, degrees, counts, rational)))
    uv = random_uv(rng, surface.domain, 300, margin=0.03)
    offsets = rng.uniform(-0.02, 0.02, len(uv))
    points = surface.points(uv) + offsets[:, None] * surface.normals(uv)
    found = surface.closest_uv(points)
    np.testing.assert_allclose(found, uv, rtol=0, atol=1e-8)
    on_surface = surface.closest_uv(surface.points(uv))
    np.testing.assert_allclose(on_surface, uv, rtol=0, atol=1e-10)


def test_closest_uv_clamps_to_the_domain_edge():
    rng = np.random.default_rng(5)
    surface = NurbsSurface(surface_data(rhino_surface(rng, (3, 3), (6, 6), True)))
    (u0, u1), (v0, v1) = surface.domain
    uv = np.column_stack([np.full(20, u1), np.linspace(v0 + 0.2, v1 - 0.2, 20)])
    s, su, sv = surface.derivatives(uv)
    outward = su / np.linalg.norm(su, axis=1, keepdims=True)
    points = s + 0.1 * outward
    found = surface.closest_uv(points)
    assert np.all(found[:, 0] == u1)
    distance = np.linalg.norm(surface.points(found) - points, axis=1)
    assert np.all(distance <= 0.1 + 1e-12)
    # the found point is a constrained minimum: no better point nearby along the edge
    for dv in (-1e-4, 1e-4):
        nearby = np.column_stack([found[:, 0], np.clip(found[:, 1] + dv, v0, v1)])
        assert np.all(np.linalg.norm(surface.points(nearby) - points, axis=1) >= distance - 1e-15)


# --------------------------------------------------------------------------
# Length and polyline
# --------------------------------------------------------------------------


@pytest.mark.parametrize("radius,angle", [(1.0, np.pi / 2), (2.5, 2.0), (0.3, 0.2), (7.0, 3.0)])
def test_rational_arc_length(radius, angle):
    arc = NurbsCurve(arc_data(radius, angle))
    np.testing.assert_allclose(np.linalg.norm(arc.points(np.linspace(0, 1, 50)), axis=1), radius, atol=1e-13)
    assert arc.length() == pytest.approx(radius * angle, rel=1e-12)


def test_full_circle_and_straight_curve_lengths():
    circle = NurbsCurve(rhino_curve_data(rhino3dm.NurbsCurve.CreateFromCircle(rhino3dm.Circle(1.7))))
    assert circle.length() == pytest.approx(2 * np.pi * 1.7, rel=1e-12)
    rng = np.random.default_rng(2)
    direction = np.array([0.3, -0.5, 0.8])
    stations = np.sort(rng.uniform(0, 4, 9))  # monotone control points on a line -> monotone curve
    knots = np.concatenate([np.zeros(3), np.sort(rng.uniform(0, 1, 5)), np.ones(3)])
    line = NurbsCurve(NurbsCurveData(3, stations[:, None] * direction, rng.uniform(0.5, 2, 9), knots))
    expected = (stations[-1] - stations[0]) * np.linalg.norm(direction)
    assert line.length() == pytest.approx(expected, rel=1e-12)


def chord_deviation(curve, params, samples=24):
    """Max distance of dense curve samples between consecutive ``params`` from the chord joining their ends."""
    a, b = params[:-1], params[1:]
    s = np.linspace(0, 1, samples + 2)[1:-1]
    dense = curve.points((a[:, None] + (b - a)[:, None] * s).ravel()).reshape(len(a), samples, 3)
    start, end = curve.points(a), curve.points(b)
    chord = end - start
    f = np.einsum("ikj,ij->ik", dense - start[:, None], chord) / np.einsum("ij,ij->i", chord, chord)[:, None]
    foot = start[:, None] + np.clip(f, 0, 1)[..., None] * chord[:, None]
    return np.linalg.norm(dense - foot, axis=-1).max()


@pytest.mark.parametrize(
    "degree,count,rational,periodic", [(3, 7, True, False), (2, 6, True, True), (5, 9, False, False)]
)
@pytest.mark.parametrize("relative", [1e-4, None])
def test_polyline_deviation_bound_holds(degree, count, rational, periodic, relative):
    rng = np.random.default_rng(17)
    curve = NurbsCurve(rhino_curve_data(rhino_curve(rng, degree, count, rational, periodic)))
    size = np.linalg.norm(np.ptp(curve.data.control_points, axis=0))
    tolerance = 1e-7 * size if relative is None else relative * size
    params = curve.polyline_parameters(None if relative is None else tolerance)
    polyline = curve.polyline(None if relative is None else tolerance)
    assert params[0] == curve.domain[0] and params[-1] == curve.domain[1] and np.all(np.diff(params) > 0)
    assert len(polyline) == len(params) >= 64
    assert chord_deviation(curve, params) < tolerance
    np.testing.assert_array_equal(polyline[0], curve.points(curve.domain[0])[0])
    if periodic:
        np.testing.assert_array_equal(polyline[-1], polyline[0])
    else:
        np.testing.assert_array_equal(polyline[-1], curve.points(curve.domain[1])[0])
    # the polyline's length approaches the curve's from below
    chords = np.linalg.norm(np.diff(polyline, axis=0), axis=1).sum()
    assert chords <= curve.length() * (1 + 1e-14)


def test_polyline_of_a_circle_is_within_tolerance_of_the_radius():
    circle = NurbsCurve(rhino_curve_data(rhino3dm.NurbsCurve.CreateFromCircle(rhino3dm.Circle(1.0))))
    polyline = circle.polyline(max_deviation=1e-5)
    mids = 0.5 * (polyline[1:] + polyline[:-1])  # chord midpoints sit at the largest deviation for a circle
    assert np.all(1.0 - np.linalg.norm(mids, axis=1) < 1e-5)
    assert np.array_equal(polyline[-1], polyline[0])


# --------------------------------------------------------------------------
# Interpolation
# --------------------------------------------------------------------------


def chord_parameters(points):
    d = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
    return d / d[-1]


@pytest.mark.parametrize("degree", [1, 2, 3, 5])
def test_interpolate_open_curve_round_trip(degree):
    rng = np.random.default_rng(degree)
    points = np.cumsum(rng.uniform(0.2, 1.0, (12, 3)), axis=0)
    data = interpolate_curve(points, degree=degree)
    curve = NurbsCurve(data)
    params = chord_parameters(points)
    assert curve.domain == (0.0, 1.0)
    np.testing.assert_allclose(curve.points(params), points, atol=1e-10)
    rc = curve_to_rhino(data, rhino3dm)
    assert rc.IsValid and not rc.IsPeriodic
    np.testing.assert_allclose([xyz(rc.PointAt(t)) for t in params], points, atol=1e-10)


@pytest.mark.parametrize("degree", [2, 3])
def test_interpolate_closed_curve_is_periodic_and_passes_through_points(degree):
    angles = np.linspace(0, 2 * np.pi, 10)
    points = np.column_stack([np.cos(angles) * (1 + 0.2 * np.sin(3 * angles)), np.sin(angles), 0.1 * np.cos(angles)])
    points[-1] = points[0]
    data = interpolate_curve(points, degree=degree, closed=True)
    assert data.periodic
    np.testing.assert_array_equal(data.control_points[-degree:], data.control_points[:degree])
    curve = NurbsCurve(data)
    assert curve.is_closed
    params = chord_parameters(points)
    np.testing.assert_allclose(curve.points(params), points, atol=1e-10)
    start, end = curve.derivatives(np.array([0.0, 1.0]), order=degree - 1)[1:].transpose(1, 0, 2)
    np.testing.assert_allclose(start, end, atol=1e-9)  # C^(degree-1) across the seam
    rc = curve_to_rhino(data, rhino3dm)
    assert rc.IsValid and rc.IsPeriodic
    np.testing.assert_allclose([xyz(rc.PointAt(t)) for t in params], points, atol=1e-10)


def test_interpolate_surface_round_trip():
    u, v = np.meshgrid(np.linspace(-1, 1, 7), np.linspace(-1, 1, 5), indexing="ij")
    grid = np.stack([u + 0.1 * v**2, v, 0.3 * np.sin(u) * np.cos(v)], axis=-1)
    data = interpolate_surface(grid, degree_u=3, degree_v=2)
    surface = NurbsSurface(data)
    pu = np.mean([chord_parameters(grid[:, j]) for j in range(grid.shape[1])], axis=0)
    pv = np.mean([chord_parameters(grid[i]) for i in range(grid.shape[0])], axis=0)
    uu, vv = np.meshgrid(pu, pv, indexing="ij")
    uv = np.column_stack([uu.ravel(), vv.ravel()])
    np.testing.assert_allclose(surface.points(uv), grid.reshape(-1, 3), atol=1e-10)
    rs = surface_to_rhino(data, rhino3dm)
    assert rs.IsValid
    np.testing.assert_allclose([xyz(rs.PointAt(a, b)) for a, b in uv], grid.reshape(-1, 3), atol=1e-10)


def test_interpolation_rejects_bad_input():
    with pytest.raises(InputError, match="duplicates"):
        interpolate_curve(np.array([[0, 0, 0], [1, 0, 0], [1, 0, 0], [2, 1, 0], [3, 0, 0]], float))
    with pytest.raises(InputError, match="at least 4 points"):
        interpolate_curve(np.eye(3))
    with pytest.raises(InputError, match="last point equal to the first"):
        interpolate_curve(np.random.default_rng(0).normal(size=(6, 3)), closed=True)
    with pytest.raises(InputError, match="grid"):
        interpolate_surface(np.zeros((4, 3)))


def test_invalid_data_raise_input_error():
    good = arc_data(1.0, 1.0)
    with pytest.raises(InputError, match="knots"):
        NurbsCurve(NurbsCurveData(2, good.control_points, good.weights, np.array([0.0, 1.0])))
    with pytest.raises(InputError, match="weight"):
        NurbsCurve(NurbsCurveData(2, good.control_points, np.array([1.0, 0.0, 1.0]), good.knots))
    with pytest.raises(InputError, match="decreasing"):
        NurbsCurve(NurbsCurveData(2, good.control_points, good.weights, np.array([0.0, 1.0, 0.5, 1.0])))
    with pytest.raises(InputError, match="control net"):
        NurbsSurface(NurbsSurfaceData(1, 1, np.zeros((2, 3)), np.ones(2), np.array([0.0, 1.0]), np.array([0.0, 1.0])))


# --------------------------------------------------------------------------
# .3dm round trips
# --------------------------------------------------------------------------


def test_round_trip_through_a_3dm_file(tmp_path):
    rng = np.random.default_rng(23)
    curves = [
        rhino_curve(rng, 3, 8, True, True),
        rhino_curve(rng, 2, 5, True, False),
        rhino_curve(rng, 3, 6, False, False),
    ]
    surfaces = [rhino_surface(rng, (3, 2), (6, 4), True), rhino_surface(rng, (3, 3), (5, 5), False)]
    curve_datas = [rhino_curve_data(c) for c in curves]
    surface_datas = [surface_data(s) for s in surfaces]
    model = rhino3dm.File3dm()
    for data in curve_datas:
        model.Objects.AddCurve(curve_to_rhino(data, rhino3dm))
    for data in surface_datas:
        model.Objects.AddSurface(surface_to_rhino(data, rhino3dm))
    path = tmp_path / "round_trip.3dm"
    assert model.Write(str(path), 8)
    back = rhino3dm.File3dm.Read(str(path))
    geometry = [obj.Geometry for obj in back.Objects]
    back_curves = [g for g in geometry if isinstance(g, rhino3dm.NurbsCurve)]
    back_surfaces = [g for g in geometry if isinstance(g, rhino3dm.NurbsSurface)]
    assert len(back_curves) == 3 and len(back_surfaces) == 2
    for original, rc, data in zip(curves, back_curves, curve_datas):
        read = rhino_curve_data(rc)
        assert read.degree == data.degree and read.periodic == data.periodic == original.IsPeriodic
        np.testing.assert_allclose(read.control_points, data.control_points, rtol=0, atol=1e-14)
        np.testing.assert_allclose(read.weights, data.weights, rtol=0, atol=1e-15)
        np.testing.assert_array_equal(read.knots, data.knots)
        t = np.linspace(*NurbsCurve(read).domain, 17)
        np.testing.assert_allclose([xyz(original.PointAt(x)) for x in t], NurbsCurve(read).points(t), atol=1e-10)
    for original, rs, data in zip(surfaces, back_surfaces, surface_datas):
        read = surface_data(rs)
        assert (read.degree_u, read.degree_v) == (data.degree_u, data.degree_v)
        np.testing.assert_allclose(read.control_points, data.control_points, rtol=0, atol=1e-14)
        np.testing.assert_allclose(read.weights, data.weights, rtol=0, atol=1e-15)
        np.testing.assert_array_equal(read.knots_u, data.knots_u)
        np.testing.assert_array_equal(read.knots_v, data.knots_v)
        uv = random_uv(rng, NurbsSurface(read).domain, 10)
        expected = [xyz(original.PointAt(u, v)) for u, v in uv]
        np.testing.assert_allclose(NurbsSurface(read).points(uv), expected, atol=1e-10)


# --------------------------------------------------------------------------
# Invariants (hypothesis)
# --------------------------------------------------------------------------


@st.composite
def curve_data(draw):
    degree = draw(st.integers(1, 4))
    count = draw(st.integers(degree + 1, degree + 5))
    coords = st.floats(-10, 10, allow_nan=False)
    points = np.array(draw(st.lists(st.tuples(coords, coords, coords), min_size=count, max_size=count)))
    weights = np.array(draw(st.lists(st.floats(0.2, 5.0), min_size=count, max_size=count)))
    gaps = np.array(draw(st.lists(st.floats(0.1, 3.0), min_size=count - degree, max_size=count - degree)))
    interior = np.cumsum(gaps)
    knots = np.concatenate([np.zeros(degree - 1), [0.0], interior, np.full(degree - 1, interior[-1])])
    return NurbsCurveData(degree, points, weights, knots)


KINKED = NurbsCurveData(1, np.array([[0.0, 0, 0], [0, 0, 0], [0, 0, 1]]), np.ones(3), np.array([0.0, 0.5, 0.6]))
"""A polyline whose tangent jumps at the knot 0.5, which ``linspace(0, 0.6, 25)`` passes through."""


@settings(max_examples=40, deadline=None)
@given(curve_data(), st.floats(0.1, 10.0), st.floats(-5.0, 5.0), st.floats(0.05, 20.0))
@example(KINKED, 1.0, 1.0, 1.0)
def test_affine_and_weight_scaling_invariance(data, knot_scale, knot_shift, weight_scale):
    curve = NurbsCurve(data)
    t = np.linspace(*curve.domain, 25)
    points = curve.points(t)
    matrix = np.array([[1.0, 0.3, -0.2], [0.1, 2.0, 0.4], [0.0, -0.5, 0.7]])
    shift = np.array([1.0, -2.0, 3.0])
    moved = NurbsCurve(NurbsCurveData(data.degree, data.control_points @ matrix.T + shift, data.weights, data.knots))
    np.testing.assert_allclose(moved.points(t), points @ matrix.T + shift, atol=1e-9)
    rescaled = NurbsCurve(NurbsCurveData(data.degree, data.control_points, data.weights * weight_scale, data.knots))
    np.testing.assert_allclose(rescaled.points(t), points, atol=1e-9)
    reparam = NurbsCurve(
        NurbsCurveData(data.degree, data.control_points, data.weights, data.knots * knot_scale + knot_shift)
    )
    np.testing.assert_allclose(reparam.points(t * knot_scale + knot_shift), points, atol=1e-9)
    # Tangents only off the interior knots: where a C0 curve kinks, round-off of the shifted parameter picks a side.
    knots = np.unique(data.knots)[1:-1]
    smooth = t[np.abs(t[:, None] - knots[None, :]).min(axis=1, initial=np.inf) > 1e-9 * np.ptp(curve.domain)]
    tangents = curve.derivatives(smooth, 1)[1]
    np.testing.assert_allclose(
        reparam.derivatives(smooth * knot_scale + knot_shift, 1)[1] * knot_scale,
        tangents,
        atol=1e-7 * max(1.0, np.abs(tangents).max()),
    )


@settings(max_examples=25, deadline=None)
@given(curve_data())
def test_length_bounds(data):
    curve = NurbsCurve(data)
    length = curve.length()
    ends = curve.points(np.array(curve.domain))
    control_polygon = np.linalg.norm(np.diff(data.control_points, axis=0), axis=1).sum()
    assert np.linalg.norm(ends[1] - ends[0]) <= length * (1 + 1e-12) + 1e-12
    polyline = curve.polyline(max_deviation=1e-3 * (1.0 + control_polygon))
    assert np.linalg.norm(np.diff(polyline, axis=0), axis=1).sum() <= length * (1 + 1e-12) + 1e-12
    assert length <= control_polygon * (1 + 1e-12) + 1e-12  # knot insertion cuts corners, rational or not
