"""Target surfaces: analytic hypar, built-in NURBS cases, curvature signs, closest points, .3dm output."""

import numpy as np
import pytest
import rhino3dm
from hypothesis import given
from hypothesis import settings
from hypothesis import strategies as st

from compas_curvefold.errors import InputError
from compas_curvefold.geometry.nurbs import NurbsSurface
from compas_curvefold.geometry.surfaces import HyparSurface
from compas_curvefold.geometry.surfaces import NurbsTargetSurface
from compas_curvefold.geometry.surfaces import bump
from compas_curvefold.geometry.surfaces import cylinder
from compas_curvefold.geometry.surfaces import saddle
from compas_curvefold.geometry.surfaces import saddle_bump
from compas_curvefold.geometry.surfaces import surface_from_name
from compas_curvefold.io.rhino.convert import surface_data
from compas_curvefold.io.rhino.convert import surface_to_rhino

NAMES = ["hypar", "saddle", "bump", "saddle_bump", "cylinder"]


def grid_uv(n=25, margin=0.0):
    g = np.linspace(margin, 1.0 - margin, n)
    u, v = np.meshgrid(g, g, indexing="ij")
    return np.column_stack([u.ravel(), v.ravel()])


def gaussian_curvature(surface, uv):
    """K = (LN - M^2) / (EG - F^2) from the surface's own first and second derivatives."""
    s, su, sv, suu, suv, svv = surface.derivatives(uv, order=2)
    n = np.cross(su, sv)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    e, f, g = (su * su).sum(1), (su * sv).sum(1), (sv * sv).sum(1)
    ll, m, nn = (suu * n).sum(1), (suv * n).sum(1), (svv * n).sum(1)
    return (ll * nn - m * m) / (e * g - f * f)


def xyz(p):
    return [p.X, p.Y, p.Z]


# --------------------------------------------------------------------------
# Hypar
# --------------------------------------------------------------------------


def test_hypar_saddle_form_matches_its_formula():
    size, height = 2.0, 0.3
    hypar = HyparSurface(size, height)
    uv = grid_uv(11)
    p = hypar.points(uv)
    np.testing.assert_allclose(p[:, 2], height * ((2 * p[:, 0] / size) ** 2 - (2 * p[:, 1] / size) ** 2), atol=1e-15)
    mids = hypar.points(np.array([[0, 0.5], [1, 0.5], [0.5, 0], [0.5, 1]], float))
    np.testing.assert_allclose(mids[:, 2], [height, height, -height, -height], atol=1e-15)


def test_hypar_forms_are_the_same_surface_turned_by_45_degrees():
    saddle_form = HyparSurface(1.0, 0.2, form="saddle")
    corners = HyparSurface(1.0, 0.2, form="corners")
    p = corners.points(grid_uv(9))
    turn = np.array([[1, -1, 0], [1, 1, 0], [0, 0, 1]]) / np.array([np.sqrt(2), np.sqrt(2), 1])[:, None]
    q = p @ turn.T  # x' = (x - y)/sqrt2, y' = (x + y)/sqrt2: z = c x y = c (y'^2 - x'^2) / 2
    c = 4 * 0.2
    np.testing.assert_allclose(q[:, 2], c * (q[:, 1] ** 2 - q[:, 0] ** 2) / 2, atol=1e-15)
    assert saddle_form.points(np.array([[0.5, 0.5]]))[0] == pytest.approx([0, 0, 0])


def test_hypar_matches_its_formula_and_corner_heights():
    size, height = 2.0, 0.3
    hypar = HyparSurface(size, height, form="corners")
    uv = grid_uv(11)
    p = hypar.points(uv)
    np.testing.assert_allclose(p[:, 0], size * (uv[:, 0] - 0.5), atol=1e-15)
    np.testing.assert_allclose(p[:, 1], size * (uv[:, 1] - 0.5), atol=1e-15)
    np.testing.assert_allclose(p[:, 2], height * (2 * p[:, 0] / size) * (2 * p[:, 1] / size), atol=1e-15)
    corners = hypar.points(np.array([[0, 0], [1, 0], [0, 1], [1, 1]], float))
    np.testing.assert_allclose(corners[:, 2], [height, -height, -height, height], atol=1e-15)
    assert hypar.domain == ((0.0, 1.0), (0.0, 1.0))
    assert hypar.name == "hypar"
    assert hypar.diagonal == pytest.approx(np.sqrt(2 * size**2 + (2 * height) ** 2), rel=1e-14)


@pytest.mark.parametrize("form", ["saddle", "corners"])
def test_hypar_to_nurbs_is_exact(form):
    hypar = HyparSurface(1.3, 0.27, form=form)
    data = hypar.to_nurbs()
    uv = np.random.default_rng(0).uniform(0, 1, (500, 2))
    nurbs = NurbsSurface(data)
    np.testing.assert_allclose(nurbs.points(uv), hypar.points(uv), rtol=0, atol=1e-12)
    for ours, exact in zip(nurbs.derivatives(uv, order=2), hypar.derivatives(uv, order=2)):
        np.testing.assert_allclose(ours, exact, rtol=0, atol=1e-12)
    rs = surface_to_rhino(data, rhino3dm)  # an independent evaluator agrees
    np.testing.assert_allclose([xyz(rs.PointAt(u, v)) for u, v in uv[:50]], hypar.points(uv[:50]), atol=1e-12)


def test_hypar_derivatives_and_normals():
    hypar = HyparSurface(1.0, 0.25, form="corners")
    uv = grid_uv(9, margin=0.05)
    h = 1e-6
    s, su, sv, suu, suv, svv = hypar.derivatives(uv, order=2)
    eu, ev = np.array([h, 0]), np.array([0, h])
    np.testing.assert_allclose(su, (hypar.points(uv + eu) - hypar.points(uv - eu)) / (2 * h), atol=1e-8)
    np.testing.assert_allclose(sv, (hypar.points(uv + ev) - hypar.points(uv - ev)) / (2 * h), atol=1e-8)
    fd_suv = (hypar.derivatives(uv + ev)[1] - hypar.derivatives(uv - ev)[1]) / (2 * h)
    np.testing.assert_allclose(suv, fd_suv, atol=1e-7)
    np.testing.assert_allclose(suu, 0.0, atol=0)
    np.testing.assert_allclose(svv, 0.0, atol=0)
    n = hypar.normals(uv)
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-15)
    np.testing.assert_allclose((n * su).sum(1), 0.0, atol=1e-15)
    np.testing.assert_allclose((n * sv).sum(1), 0.0, atol=1e-15)
    assert np.all(n[:, 2] > 0)


def test_hypar_gaussian_curvature_is_the_closed_form():
    size, height = 1.0, 0.25
    hypar = HyparSurface(size, height, form="corners")
    uv = grid_uv(15)
    p = hypar.points(uv)
    c = 4 * height / size**2  # z = c x y
    expected = -(c**2) / (1 + c**2 * (p[:, 0] ** 2 + p[:, 1] ** 2)) ** 2
    np.testing.assert_allclose(gaussian_curvature(hypar, uv), expected, rtol=1e-12)
    saddle_form = HyparSurface(size, height)
    p = saddle_form.points(uv)  # z = c (x^2 - y^2)
    expected = -4 * c**2 / (1 + 4 * c**2 * (p[:, 0] ** 2 + p[:, 1] ** 2)) ** 2
    np.testing.assert_allclose(gaussian_curvature(saddle_form, uv), expected, rtol=1e-12)


@settings(max_examples=30, deadline=None)
@given(
    st.floats(0.5, 5.0),
    st.floats(0.05, 0.3),
    st.floats(0.05, 0.95),
    st.floats(0.05, 0.95),
    st.floats(-0.05, 0.05),
)
def test_hypar_closest_uv_recovers_normal_offsets(size, relative_height, u, v, relative_offset):
    hypar = HyparSurface(size, relative_height * size, form="corners" if u < 0.5 else "saddle")
    uv = np.array([[u, v]])
    point = hypar.points(uv) + relative_offset * size * hypar.normals(uv)
    np.testing.assert_allclose(hypar.closest_uv(point), uv, rtol=0, atol=1e-8)


# --------------------------------------------------------------------------
# Built-in NURBS cases
# --------------------------------------------------------------------------


@pytest.mark.parametrize("factory", [saddle, bump, saddle_bump])
def test_freeform_cases_shape(factory):
    size = 1.0
    surface = factory()
    data = surface.to_nurbs()
    assert isinstance(surface, NurbsTargetSurface)
    assert (data.degree_u, data.degree_v) == (3, 3)
    assert data.control_points.shape == (8, 8, 3)
    assert surface.domain == ((0.0, 1.0), (0.0, 1.0))
    corners = surface.points(np.array([[0, 0], [1, 0], [0, 1], [1, 1]], float))
    np.testing.assert_allclose(np.abs(corners[:, :2]), size / 2, atol=1e-15)
    p = surface.points(grid_uv(33))
    assert p[:, 0].min() == pytest.approx(-size / 2) and p[:, 0].max() == pytest.approx(size / 2)
    assert 0.1 * size <= np.abs(p[:, 2]).max() <= 0.3 * size
    assert surface.diagonal >= np.sqrt(2) * size


def test_saddle_is_not_a_hypar():
    surface = saddle()
    uv = grid_uv(9)
    p = surface.points(uv)
    a = np.column_stack([p[:, 0] * p[:, 1], np.ones(len(p))])  # best z = c x y + d
    residual = np.linalg.lstsq(a, p[:, 2], rcond=None)[1]
    assert np.sqrt(residual[0] / len(p)) > 1e-2


@pytest.mark.parametrize(
    "name,sign", [("hypar", -1), ("saddle", -1), ("bump", 1), ("saddle_bump", 0), ("cylinder", None)]
)
def test_gaussian_curvature_signs(name, sign):
    surface = surface_from_name(name)
    k = gaussian_curvature(surface, grid_uv(31, margin=0.01))
    if sign is None:
        np.testing.assert_allclose(k, 0.0, atol=1e-9)
    elif sign == 0:
        assert k.max() > 0.5 and k.min() < -0.5
    else:
        assert np.all(sign * k > 0.1)


def test_cylinder_is_exact_and_rational():
    size, radius = 1.0, 0.8
    surface = cylinder(size, radius)
    data = surface.to_nurbs()
    assert data.degree_u == 2 and not np.all(data.weights == 1.0)
    half = np.arcsin(size / (2 * radius))
    centre_z = -radius * np.cos(half)  # the arc's ends sit at z = 0
    p = surface.points(np.random.default_rng(1).uniform(0, 1, (1000, 2)))
    np.testing.assert_allclose(np.hypot(p[:, 0], p[:, 2] - centre_z), radius, rtol=0, atol=1e-12)
    assert np.all(np.abs(p[:, 1]) <= size / 2 + 1e-15)
    ends = surface.points(np.array([[0, 0], [1, 1], [0.5, 0.5]]))
    np.testing.assert_allclose(ends[:2, [0, 2]], [[-size / 2, 0], [size / 2, 0]], atol=1e-15)
    assert ends[2, 2] == pytest.approx(radius + centre_z, abs=1e-15)
    rs = surface_to_rhino(data, rhino3dm)
    uv = grid_uv(5)
    np.testing.assert_allclose([xyz(rs.PointAt(u, v)) for u, v in uv], surface.points(uv), atol=1e-12)


def test_cylinder_with_a_given_angle():
    surface = cylinder(size=2.0, radius=1.5, angle=2.5)
    p = surface.points(grid_uv(21))
    centre_z = -1.5 * np.cos(1.25)
    np.testing.assert_allclose(np.hypot(p[:, 0], p[:, 2] - centre_z), 1.5, atol=1e-12)
    assert p[:, 0].max() == pytest.approx(1.5 * np.sin(1.25), abs=1e-14)
    opening = np.arctan2(p[:, 0], p[:, 2] - centre_z)
    assert np.ptp(opening) == pytest.approx(2.5, abs=1e-12)


@pytest.mark.parametrize("kwargs", [{"size": 2.0, "radius": 0.8}, {"angle": 3.2}, {"radius": -1.0}])
def test_cylinder_rejects_impossible_shapes(kwargs):
    with pytest.raises(InputError):
        cylinder(**kwargs)


@pytest.mark.parametrize("name", NAMES)
def test_closest_uv_on_every_case(name):
    surface = surface_from_name(name)
    rng = np.random.default_rng(4)
    uv = rng.uniform(0.03, 0.97, (200, 2))
    offsets = rng.uniform(-0.05, 0.05, len(uv)) * surface.diagonal
    points = surface.points(uv) + offsets[:, None] * surface.normals(uv)
    np.testing.assert_allclose(surface.closest_uv(points), uv, rtol=0, atol=1e-8)


@pytest.mark.parametrize("name", NAMES)
def test_derivatives_match_central_differences(name):
    surface = surface_from_name(name)
    uv = grid_uv(7, margin=0.1)
    h = 1e-6
    s, su, sv = surface.derivatives(uv, order=1)
    np.testing.assert_allclose(s, surface.points(uv), atol=0)
    for d, e in ((su, np.array([h, 0])), (sv, np.array([0, h]))):
        np.testing.assert_allclose(d, (surface.points(uv + e) - surface.points(uv - e)) / (2 * h), atol=1e-8)
    n = surface.normals(uv)
    np.testing.assert_allclose(np.cross(su, sv) / np.linalg.norm(np.cross(su, sv), axis=1)[:, None], n, atol=1e-15)


# --------------------------------------------------------------------------
# Names, scaling and .3dm output
# --------------------------------------------------------------------------


@pytest.mark.parametrize("name", NAMES)
def test_surface_from_name_scales_with_size(name):
    unit, double = surface_from_name(name), surface_from_name(name, size=2.0)
    assert unit.name == name and double.name == name
    uv = grid_uv(6)
    np.testing.assert_allclose(double.points(uv), 2.0 * unit.points(uv), atol=1e-14)
    assert double.diagonal == pytest.approx(2.0 * unit.diagonal, rel=1e-14)


def test_unknown_name_lists_the_valid_ones():
    with pytest.raises(InputError) as error:
        surface_from_name("torus")
    message = str(error.value)
    assert "torus" in message and all(name in message for name in NAMES)


@pytest.mark.parametrize("name", NAMES)
def test_to_nurbs_survives_a_3dm_file(name, tmp_path):
    surface = surface_from_name(name)
    model = rhino3dm.File3dm()
    model.Objects.AddSurface(surface_to_rhino(surface.to_nurbs(), rhino3dm))
    path = tmp_path / f"{name}.3dm"
    assert model.Write(str(path), 8)
    geometry = [obj.Geometry for obj in rhino3dm.File3dm.Read(str(path)).Objects]
    assert len(geometry) == 1 and isinstance(geometry[0], rhino3dm.NurbsSurface)
    back = NurbsTargetSurface(surface_data(geometry[0]), name=name)
    uv = grid_uv(9)
    np.testing.assert_allclose(back.points(uv), surface.points(uv), rtol=0, atol=1e-12)
    np.testing.assert_allclose([xyz(geometry[0].PointAt(u, v)) for u, v in uv], surface.points(uv), atol=1e-12)


def test_to_nurbs_returns_a_copy():
    surface = bump()
    data = surface.to_nurbs()
    data.control_points[:] = 0.0
    assert np.abs(surface.to_nurbs().control_points).max() > 0.1
