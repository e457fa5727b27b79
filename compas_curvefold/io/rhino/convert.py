"""Rhino geometry (rhino3dm or RhinoCommon) to and from numpy and NURBS data: the one conversion layer.

Every function that builds Rhino geometry takes the geometry module ``G`` to
build it with -- ``Rhino.Geometry`` inside Rhino 8, ``rhino3dm`` in the Hops
server, the .3dm writers and the tests -- and uses only what both provide
(``Point3d``, ``PolylineCurve``, ``LineCurve``, ``Mesh()``, ``Vertices.Add``,
``Faces.AddFace``, ``NurbsSurface.Create``, ``NurbsCurve``).  Readers
duck-type: they accept rhino3dm and RhinoCommon objects alike (their NURBS
control points differ: rhino3dm gives homogeneous ``Point4d``, RhinoCommon a
``ControlPoint`` with a Euclidean ``Location`` and a ``Weight``).
"""

from __future__ import annotations

import importlib

import numpy as np
import rhino3dm

from compas_curvefold.errors import InputError
from compas_curvefold.geometry.nurbs import NurbsCurve
from compas_curvefold.geometry.nurbs import NurbsCurveData
from compas_curvefold.geometry.nurbs import NurbsSurfaceData
from compas_curvefold.geometry.nurbs import reverse_u


def geometry_module(G=None):
    """The module to build Rhino geometry with.

    Parameters
    ----------
    G : module, optional
        Returned as is when given.

    Returns
    -------
    module
        ``G``; else ``Rhino.Geometry`` when importable (inside Rhino); else ``rhino3dm``.
    """
    if G is not None:
        return G
    try:
        return importlib.import_module("Rhino.Geometry")
    except ImportError:
        return importlib.import_module("rhino3dm")


def _size(collection):
    """Item count of a rhino3dm list (``len``) or a RhinoCommon list (``Count``)."""
    count = getattr(collection, "Count", None)
    return int(count) if count is not None else len(collection)


def _homogeneous(point):
    """(x w, y w, z w, w) of a rhino3dm ``Point4d`` or a RhinoCommon ``ControlPoint``."""
    if hasattr(point, "W"):
        return point.X, point.Y, point.Z, point.W
    location, weight = point.Location, point.Weight
    return location.X * weight, location.Y * weight, location.Z * weight, weight


def _euclidean(homogeneous):
    """Control points (..., 3) and weights (...) from homogeneous rows (..., 4)."""
    homogeneous = np.asarray(homogeneous, dtype=float)
    weights = homogeneous[..., 3]
    return homogeneous[..., :3] / weights[..., None], weights


def point_array(points):
    """(n, 3) float from Rhino points (``Point3d``, ``Point3f``, anything with X, Y, Z) or coordinate rows."""
    rows = [(p.X, p.Y, p.Z) if hasattr(p, "X") else tuple(p) for p in points]
    array = np.asarray(rows, dtype=float).reshape(len(rows), -1)
    if array.shape[1] == 2:
        array = np.column_stack([array, np.zeros(len(array))])
    if array.shape[1] != 3:
        raise InputError(f"points have {array.shape[1]} coordinates; give 3D points")
    return array


def curve_data(curve):
    """NURBS data of any Rhino curve (NURBS, polyline, line, arc, poly curve; rhino3dm or RhinoCommon).

    Returns
    -------
    NurbsCurveData
    """
    to_nurbs = getattr(curve, "ToNurbsCurve", None)
    nurbs = to_nurbs() if to_nurbs is not None else None
    if nurbs is None:
        raise InputError(
            f"a crease is a {type(curve).__name__}, not a curve; give NURBS, polyline, line, arc or poly curves"
        )
    points = nurbs.Points
    control_points, weights = _euclidean([_homogeneous(points[i]) for i in range(_size(points))])
    knots = nurbs.Knots
    return NurbsCurveData(
        degree=int(nurbs.Degree),
        control_points=control_points,
        weights=weights,
        knots=np.array([knots[i] for i in range(_size(knots))], dtype=float),
        periodic=bool(nurbs.IsPeriodic),
    )


def curve_points(curve):
    """A dense polyline along a Rhino curve, (k, 3) float, model units.

    A ``PolylineCurve`` gives its own vertices, exactly; any other curve is
    sampled through its NURBS form to 1e-7 of its control polygon's size
    (``nurbs.NurbsCurve.polyline``).  Closed curves end on their first point.
    """
    if hasattr(curve, "PointCount") and hasattr(curve, "Point"):
        return point_array([curve.Point(i) for i in range(int(curve.PointCount))])
    return NurbsCurve(curve_data(curve)).polyline()


def surface_data(surface):
    """NURBS data of a Rhino surface, ``BrepFace`` or one-face ``Brep`` (rhino3dm or RhinoCommon).

    A face's trims are ignored (its untrimmed surface is used); a face whose
    orientation is reversed has its u reversed, as ``curvefold run`` does, so
    the normal stays Rhino's.

    Returns
    -------
    NurbsSurfaceData
    """
    if hasattr(surface, "Faces") and hasattr(surface, "Surfaces"):
        count = _size(surface.Faces)
        if count != 1:
            raise InputError(f"the surface is a Brep with {count} faces; give a single surface or a one-face Brep")
        surface = surface.Faces[0]
    flipped = bool(getattr(surface, "OrientationIsReversed", False))
    underlying = getattr(surface, "UnderlyingSurface", None)
    if underlying is not None:
        surface = underlying()
    to_nurbs = getattr(surface, "ToNurbsSurface", None)
    nurbs = to_nurbs() if to_nurbs is not None else None
    if nurbs is None:
        raise InputError(f"the surface is a {type(surface).__name__}, not a surface; give a surface or one-face Brep")
    points = nurbs.Points
    rows = [[_homogeneous(points.GetControlPoint(i, j)) for j in range(points.CountV)] for i in range(points.CountU)]
    control_points, weights = _euclidean(rows)
    data = NurbsSurfaceData(
        degree_u=int(nurbs.Degree(0)),
        degree_v=int(nurbs.Degree(1)),
        control_points=control_points,
        weights=weights,
        knots_u=np.array([nurbs.KnotsU[i] for i in range(_size(nurbs.KnotsU))], dtype=float),
        knots_v=np.array([nurbs.KnotsV[i] for i in range(_size(nurbs.KnotsV))], dtype=float),
    )
    return reverse_u(data) if flipped else data


def mesh_arrays(mesh):
    """Vertices (n, 3) and faces (f, 4) of a Rhino mesh (triangles repeat their last vertex)."""
    vertices = mesh.Vertices
    count = _size(vertices)
    at = getattr(vertices, "Point3dAt", None)
    points = point_array([at(i) if at is not None else vertices[i] for i in range(count)])
    rows = []
    for i in range(_size(mesh.Faces)):
        face = mesh.Faces[i]
        rows.append((face.A, face.B, face.C, face.D) if hasattr(face, "A") else tuple(face))
    return points, np.asarray(rows, dtype=int).reshape(-1, 4)


def points_to_rhino(points, G):
    """Rhino ``Point3d`` list from (n, 2) or (n, 3) coordinates."""
    return [G.Point3d(*xyz) for xyz in point_array(points).tolist()]


def polyline_to_rhino(points, G):
    """A Rhino ``PolylineCurve`` through (k, 2|3) points."""
    return G.PolylineCurve(points_to_rhino(points, G))


def lines_to_rhino(points, edges, G):
    """Rhino ``LineCurve`` objects along ``edges`` (e, 2) of ``points`` (n, 2|3)."""
    rhino_points = points_to_rhino(points, G)
    return [G.LineCurve(rhino_points[a], rhino_points[b]) for a, b in np.asarray(edges).tolist()]


def mesh_to_rhino(vertices, faces, G, colours=None):
    """A Rhino mesh from vertices (n, 2|3) and quad or triangle faces (f, 3|4).

    Parameters
    ----------
    colours : (n, 3) int, optional
        Per-vertex RGB in 0-255.

    Returns
    -------
    Mesh
        Double-precision vertices where the module supports them (RhinoCommon);
        rhino3dm stores float32.
    """
    mesh = G.Mesh()
    if hasattr(mesh.Vertices, "UseDoublePrecisionVertices"):
        mesh.Vertices.UseDoublePrecisionVertices = True
    for x, y, z in point_array(vertices).tolist():
        mesh.Vertices.Add(x, y, z)
    for face in np.asarray(faces, dtype=int).tolist():
        mesh.Faces.AddFace(*face)
    if colours is not None:
        for r, g, b in np.asarray(colours, dtype=int).tolist():
            mesh.VertexColors.Add(r, g, b)
    mesh.Normals.ComputeNormals()
    return mesh


def curve_to_rhino(data, G):
    """A Rhino ``NurbsCurve`` from ``NurbsCurveData`` (rational when any weight differs from 1).

    RhinoCommon sets a control point from its Euclidean location and weight
    (``Points.SetPoint``); rhino3dm takes the homogeneous ``Point4d`` by index.
    """
    weights = np.asarray(data.weights, dtype=float)
    control_points = np.asarray(data.control_points, dtype=float)
    curve = G.NurbsCurve(3, bool(np.any(weights != 1.0)), int(data.degree) + 1, len(weights))
    points = curve.Points
    for i, ((x, y, z), w) in enumerate(zip(control_points.tolist(), weights.tolist())):
        if hasattr(points, "SetPoint"):
            points.SetPoint(i, G.Point3d(x, y, z), w)
        else:
            points[i] = G.Point4d(x * w, y * w, z * w, w)
    for i, knot in enumerate(np.asarray(data.knots, dtype=float).tolist()):
        curve.Knots[i] = knot
    return curve


def surface_to_rhino(data, G):
    """A Rhino ``NurbsSurface`` from ``NurbsSurfaceData``.

    RhinoCommon sets a control point from its Euclidean location and weight
    (``Points.SetPoint``); rhino3dm takes the homogeneous ``Point4d`` by index.
    """
    weights = np.asarray(data.weights, dtype=float)
    control_points = np.asarray(data.control_points, dtype=float)
    count_u, count_v = weights.shape
    rational = bool(np.any(weights != 1.0))
    surface = G.NurbsSurface.Create(3, rational, int(data.degree_u) + 1, int(data.degree_v) + 1, count_u, count_v)
    points = surface.Points
    for i in range(count_u):
        for j in range(count_v):
            (x, y, z), w = control_points[i, j].tolist(), float(weights[i, j])
            if hasattr(points, "SetPoint"):
                points.SetPoint(i, j, G.Point3d(x, y, z), w)
            else:
                points[(i, j)] = G.Point4d(x * w, y * w, z * w, w)
    for i, knot in enumerate(np.asarray(data.knots_u, dtype=float).tolist()):
        surface.KnotsU[i] = knot
    for i, knot in enumerate(np.asarray(data.knots_v, dtype=float).tolist()):
        surface.KnotsV[i] = knot
    return surface


def unit_system(name):
    """The rhino3dm ``UnitSystem`` of a unit name (case-insensitive), e.g. ``"Meters"``; InputError when unknown."""
    systems = {key.casefold(): value for key, value in rhino3dm.UnitSystem.__members__.items()}
    if name.casefold() not in systems:
        raise InputError(f"unknown units '{name}'; use a rhino3dm UnitSystem name such as 'Meters' or 'Millimeters'")
    return systems[name.casefold()]
