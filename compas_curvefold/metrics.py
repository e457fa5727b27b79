"""The validation harness: discrete developability, isometry and fidelity figures of a result.

Every function works on plain arrays: ``points`` are ``(n, 3)`` (or ``(n, 2)``,
read as ``z = 0``) floats in model units, ``faces`` an ``(f, k)`` int array of
vertex indices (``k = 3`` or ``4``), ``edges`` an ``(e, 2)`` int array.
Conventions follow DESIGN.md §3-§4:

* corner angles are ``atan2(|e1 x e2|, e1 . e2)`` between the two face edges
  leaving a vertex;
* the angle defect ``|2 pi - sum of corner angles|`` is defined on interior
  vertices only (boundary vertices lie on an edge used by one face);
* fold angles are degrees, FOLD convention (positive = valley when faces are
  counter-clockwise in the flat frame): for an edge a->b with left face L
  (traversing a->b) and right face R, ``fold = -atan2((nL x nR) . d, nL . nR)``
  with ``d = unit(b - a)``; boundary edges have fold angle 0;
* relative figures are fractions of a diagonal (a face's mean diagonal, the
  folded mesh's or the design curves' bounding-box diagonal).

:func:`measure` gathers the figures of ``report.json`` and :func:`check_limits`
judges them against :data:`LIMITS`.
"""

import numpy as np
import shapely
from scipy.spatial import cKDTree

from compas_curvefold.errors import InputError

# The figures a result must meet, per mode: key -> (operator, limit).
LIMITS = {
    "kangaroo": {
        "planarity_gain": (">=", 3.0),
        "angle_defect_max": ("<=", 0.05),
        "edge_length_drift_max": ("<=", 0.03),
        "flatness_max": ("<=", 1e-12),
        "flat_overlaps": ("==", 0),
        "crease_deviation_max": ("<=", 0.005),
        "design_coverage_max": ("<=", 0.01),
        "assignment_errors": ("==", 0),
    },
    "exact": {
        "planarity_max": ("<=", 1e-10),
        "angle_defect_max": ("<=", 1e-10),
        "edge_length_drift_max": ("<=", 1e-12),
        "flatness_max": ("<=", 1e-12),
        "flat_overlaps": ("==", 0),
        "crease_deviation_max": ("<=", 0.03),
        "crease_deviation_rms": ("<=", 0.01),
        "design_coverage_max": ("<=", 0.03),
        "assignment_errors": ("==", 0),
        "flat_clockwise_faces": ("==", 0),
    },
}

_PASSES = {
    ">=": lambda value, limit: value >= limit,
    "<=": lambda value, limit: value <= limit,
    "==": lambda value, limit: value == limit,
}
_NEGATION = {">=": "<", "<=": ">", "==": "!="}

# Sub-segments per crease edge at which crease deviation is measured.
EDGE_SAMPLES = 4
# A computed fold angle smaller than this (degrees) carries no trustworthy sign.
_SIGN_THRESHOLD = 1e-4
_TINY = 1e-300


def _as3d(points):
    """Points as an ``(n, 3)`` float array (``(n, 2)`` input gets ``z = 0``)."""
    points = np.asarray(points, dtype=float)
    if points.shape[1] == 2:
        return np.column_stack([points, np.zeros(len(points))])
    return points


def _unit(vectors):
    """Rows of ``vectors`` scaled to unit length (zero rows stay zero)."""
    lengths = np.linalg.norm(vectors, axis=-1, keepdims=True)
    return vectors / np.where(lengths > 0.0, lengths, 1.0)


def _dot(a, b):
    """Row-wise dot product over the last axis (broadcasting)."""
    return np.sum(a * b, axis=-1)


def _bbox_diagonal(points):
    """Bounding-box diagonal of ``(n, d)`` points."""
    return float(np.linalg.norm(points.max(axis=0) - points.min(axis=0)))


# --------------------------------------------------------------------------- angles


def corner_angle_sums(points, faces):
    """Sum of the corner angles of the faces around every vertex.

    Parameters
    ----------
    points : (n, 3) or (n, 2) float
        Vertex positions.
    faces : (f, k) int
        Faces as vertex indices.

    Returns
    -------
    (n,) float
        Radians; 0 at vertices used by no face.
    """
    points = _as3d(points)
    faces = np.asarray(faces)
    corners = points[faces]
    to_next = np.roll(corners, -1, axis=1) - corners
    to_prev = np.roll(corners, 1, axis=1) - corners
    sine = np.linalg.norm(np.cross(to_next, to_prev), axis=-1)
    cosine = _dot(to_next, to_prev)
    angles = np.arctan2(sine, cosine)
    return np.bincount(faces.ravel(), weights=angles.ravel(), minlength=len(points))


def boundary_vertices(faces, n):
    """Flags of the vertices that lie on a boundary edge (an edge used by exactly one face).

    Parameters
    ----------
    faces : (f, k) int
        Faces as vertex indices.
    n : int
        Number of vertices.

    Returns
    -------
    (n,) bool
    """
    edges, edge_faces = edges_from_faces(faces)
    flags = np.zeros(n, dtype=bool)
    flags[edges[edge_faces[:, 1] < 0].ravel()] = True
    return flags


def angle_defects(points, faces):
    """Angle defect ``|2 pi - sum of corner angles|`` at every interior vertex.

    Parameters
    ----------
    points : (n, 3) float
        Vertex positions.
    faces : (f, k) int
        Faces as vertex indices.

    Returns
    -------
    (n,) float
        Radians; NaN on boundary vertices.
    """
    sums = corner_angle_sums(points, faces)
    defects = np.abs(2.0 * np.pi - sums)
    defects[boundary_vertices(faces, len(sums))] = np.nan
    return defects


# --------------------------------------------------------------------------- faces


def face_planarity(points, faces):
    """Non-planarity of every face, relative to its size.

    Parameters
    ----------
    points : (n, 3) float
        Vertex positions.
    faces : (f, k) int
        Faces as vertex indices.

    Returns
    -------
    (f,) float
        Max distance of a face's vertices from its best-fit (least-squares,
        SVD) plane divided by the face's mean diagonal: the mean of
        ``|x_i - x_(i + k // 2)|`` over its corners (for a quad, the mean of its
        two diagonals).
    """
    corners = _as3d(points)[np.asarray(faces)]
    centred = corners - corners.mean(axis=1, keepdims=True)
    normals = np.linalg.svd(centred)[2][:, -1, :]
    distance = np.abs(_dot(centred, normals[:, None, :])).max(axis=1)
    k = corners.shape[1]
    diagonal = np.linalg.norm(corners - np.roll(corners, -(k // 2), axis=1), axis=-1).mean(axis=1)
    return distance / diagonal


def face_normals(points, faces):
    """Unit normals of the faces by Newell's method (right-handed with the vertex order).

    Parameters
    ----------
    points : (n, 3) float
        Vertex positions.
    faces : (f, k) int
        Faces as vertex indices.

    Returns
    -------
    (f, 3) float
    """
    corners = _as3d(points)[np.asarray(faces)]
    centred = corners - corners.mean(axis=1, keepdims=True)
    return _unit(np.cross(centred, np.roll(centred, -1, axis=1)).sum(axis=1))


def face_areas_signed(flat, faces):
    """Signed area of every face of a flat pattern (positive = counter-clockwise seen from +z).

    Parameters
    ----------
    flat : (n, 2) or (n, 3) float
        Flat pattern positions; only x and y are used.
    faces : (f, k) int
        Faces as vertex indices.

    Returns
    -------
    (f,) float
        Model units squared.
    """
    corners = np.asarray(flat, dtype=float)[np.asarray(faces)][:, :, :2]
    x, y = corners[..., 0], corners[..., 1]
    return 0.5 * np.sum(x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y, axis=1)


def clockwise_faces(flat, faces):
    """Number of faces of a flat pattern that are not counter-clockwise (signed area <= 0)."""
    return int(np.count_nonzero(face_areas_signed(flat, faces) <= 0.0))


# --------------------------------------------------------------------------- edges


def edges_from_faces(faces):
    """Every edge of a face list once, with the faces on its two sides.

    Parameters
    ----------
    faces : (f, k) int
        Faces as vertex indices.

    Returns
    -------
    edges : (e, 2) int
        Edges in order of first appearance (face by face, corner by corner),
        oriented as traversed by the first face that uses them.
    edge_faces : (e, 2) int
        ``[:, 0]`` the first face using the edge (it traverses the edge a->b:
        the left face), ``[:, 1]`` the other face or -1 on a boundary edge.

    Raises
    ------
    InputError
        When an edge is used by more than two faces.
    """
    faces = np.asarray(faces, dtype=np.int64)
    k = faces.shape[1]
    tails = faces.ravel()
    heads = np.roll(faces, -1, axis=1).ravel()
    keys = np.minimum(tails, heads) * (int(faces.max(initial=0)) + 1) + np.maximum(tails, heads)
    _, first, inverse, counts = np.unique(keys, return_index=True, return_inverse=True, return_counts=True)
    if np.any(counts > 2):
        raise InputError(
            f"the mesh is non-manifold: {int(np.count_nonzero(counts > 2))} edge(s) are used by more than two faces; "
            "give a mesh where every edge borders one or two faces"
        )
    by_edge = np.argsort(inverse.ravel(), kind="stable")
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    second = np.where(counts == 2, by_edge[np.minimum(starts + 1, len(by_edge) - 1)], -1)
    order = np.argsort(first, kind="stable")
    first, second = first[order], second[order]
    edges = np.column_stack([tails[first], heads[first]])
    edge_faces = np.column_stack([first // k, np.where(second >= 0, second // k, -1)])
    return edges, edge_faces


def edge_faces_for(faces, edges):
    """The faces on the two sides of given edges (in any orientation).

    Parameters
    ----------
    faces : (f, k) int
        Faces as vertex indices.
    edges : (e, 2) int
        Edges as vertex pairs.

    Returns
    -------
    (e, 2) int
        As ``edge_faces`` of :func:`edges_from_faces`: the first face using the
        edge, then the other one; -1 where there is none (both -1 for an edge
        no face uses).
    """
    faces = np.asarray(faces, dtype=np.int64)
    edges = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    known, known_faces = edges_from_faces(faces)
    weights = np.array([int(max(faces.max(), edges.max(initial=0))) + 1, 1])
    known_keys = np.sort(known, axis=1) @ weights
    keys = np.sort(edges, axis=1) @ weights
    order = np.argsort(known_keys)
    match = order[np.minimum(np.searchsorted(known_keys, keys, sorter=order), len(order) - 1)]
    found = known_keys[match] == keys
    return np.where(found[:, None], known_faces[match], -1)


def fold_angles(points, faces, edges, edge_faces):
    """Signed fold angle of every edge, FOLD convention (module docstring).

    Parameters
    ----------
    points : (n, 3) float
        Folded vertex positions.
    faces : (f, k) int
        Faces as vertex indices, counter-clockwise in the flat frame.
    edges : (e, 2) int
        Edges a->b, in any orientation.
    edge_faces : (e, 2) int
        The two faces of every edge (-1 for none), as from
        :func:`edges_from_faces` or :func:`edge_faces_for`; which of the two
        traverses a->b is read from ``faces``.

    Returns
    -------
    (e,) float
        Degrees in [-180, 180], positive = valley; 0 on edges with fewer than
        two faces.
    """
    points = _as3d(points)
    faces = np.asarray(faces)
    edges = np.asarray(edges).reshape(-1, 2)
    edge_faces = np.asarray(edge_faces).reshape(-1, 2)
    inner = np.all(edge_faces >= 0, axis=1)
    a, b = edges[inner, 0], edges[inner, 1]
    first, other = edge_faces[inner, 0], edge_faces[inner, 1]
    loop = faces[first]
    forward = np.any((loop == a[:, None]) & (np.roll(loop, -1, axis=1) == b[:, None]), axis=1)
    normals = face_normals(points, faces)
    left = np.where(forward[:, None], normals[first], normals[other])
    right = np.where(forward[:, None], normals[other], normals[first])
    direction = _unit(points[b] - points[a])
    sine = _dot(np.cross(left, right), direction)
    cosine = _dot(left, right)
    angles = np.zeros(len(edges))
    angles[inner] = -np.degrees(np.arctan2(sine, cosine))
    return angles


def assign_mountain_valley(fold_angle, edge_kind):
    """FOLD assignment of every edge from its kind and signed fold angle.

    Parameters
    ----------
    fold_angle : (e,) float
        Degrees, positive = valley.
    edge_kind : (e,) str
        ``"boundary"``, ``"crease"`` or ``"ruling"``.

    Returns
    -------
    (e,) str
        ``"B"`` on boundary edges, else ``"V"`` (angle > 0), ``"M"`` (angle < 0)
        or ``"F"`` (angle exactly 0: FOLD allows ``F`` only with angle 0).
    """
    fold_angle = np.asarray(fold_angle, dtype=float)
    folded = np.where(fold_angle > 0.0, "V", np.where(fold_angle < 0.0, "M", "F"))
    return np.where(np.asarray(edge_kind) == "boundary", "B", folded)


def edge_lengths(points, edges):
    """Length of every edge, model units, ``(e,)``."""
    points = _as3d(points)
    edges = np.asarray(edges).reshape(-1, 2)
    return np.linalg.norm(points[edges[:, 1]] - points[edges[:, 0]], axis=1)


def edge_length_drift(folded, flat, edges):
    """Relative change of every edge's length between the folded mesh and its flat pattern.

    Parameters
    ----------
    folded : (n, 3) float
        Folded vertex positions.
    flat : (n, 2) or (n, 3) float
        Flat pattern positions.
    edges : (e, 2) int
        Edges.

    Returns
    -------
    (e,) float
        ``|l_flat - l_folded| / l_folded``.
    """
    folded_length = edge_lengths(folded, edges)
    return np.abs(edge_lengths(flat, edges) - folded_length) / folded_length


def assignment_errors(points, faces, edges, edge_faces, assignment, stored_angle):
    """Number of mountain/valley assignments that contradict the fold angles.

    Counted per edge, and added up: an edge with fewer than two faces not
    assigned ``"B"`` (or ``"C"``); an ``"M"`` with a positive or a ``"V"`` with a
    negative stored angle; an ``"M"`` or ``"V"`` whose recomputed dihedral is
    larger than 1e-4 degrees and of the opposite sign.

    Parameters
    ----------
    points : (n, 3) float
        Folded vertex positions.
    faces : (f, k) int
        Faces.
    edges : (e, 2) int
        Edges.
    edge_faces : (e, 2) int
        The two faces of every edge, -1 for none.
    assignment : (e,) str
        FOLD assignments.
    stored_angle : (e,) float
        The stored fold angles, degrees.

    Returns
    -------
    int
    """
    assignment = np.asarray(assignment)
    stored_angle = np.asarray(stored_angle, dtype=float)
    inner = np.all(np.asarray(edge_faces) >= 0, axis=1)
    computed = fold_angles(points, faces, edges, edge_faces)
    mountain, valley = assignment == "M", assignment == "V"
    loose = ~inner & ~np.isin(assignment, ["B", "C"])
    stored_wrong = inner & ((mountain & (stored_angle > 0.0)) | (valley & (stored_angle < 0.0)))
    signed = np.abs(computed) > _SIGN_THRESHOLD
    computed_wrong = inner & signed & ((mountain & (computed > 0.0)) | (valley & (computed < 0.0)))
    return int(np.count_nonzero(loose) + np.count_nonzero(stored_wrong) + np.count_nonzero(computed_wrong))


# --------------------------------------------------------------------------- flat pattern


def flatness(flat_points, diagonal):
    """Max distance of the flat pattern from its best-fit plane, relative to ``diagonal``.

    Parameters
    ----------
    flat_points : (n, 2) or (n, 3) float
        Flat pattern positions; ``(n, 2)`` is flat by construction (0).
    diagonal : float
        Reference length, model units (the folded mesh's bounding-box diagonal).

    Returns
    -------
    float
    """
    flat_points = np.asarray(flat_points, dtype=float)
    if flat_points.shape[1] == 2:
        return 0.0
    centred = flat_points - flat_points.mean(axis=0)
    normal = np.linalg.svd(centred, full_matrices=False)[2][-1]
    return float(np.abs(centred @ normal).max() / diagonal)


def flat_overlaps(flat, faces, tol=1e-9):
    """Number of pairs of faces of a flat pattern whose interiors overlap.

    Parameters
    ----------
    flat : (n, 2) or (n, 3) float
        Flat pattern positions; only x and y are used.
    faces : (f, k) int
        Faces.
    tol : float
        A pair counts when the area of its intersection exceeds ``tol`` times
        the smaller face's area; neighbours sharing an edge or a vertex only
        touch.

    Returns
    -------
    int
    """
    corners = np.asarray(flat, dtype=float)[np.asarray(faces)][:, :, :2]
    polygons = shapely.make_valid(shapely.polygons(corners))
    pairs = shapely.STRtree(polygons).query(polygons, predicate="intersects")
    pairs = pairs[:, pairs[0] < pairs[1]]
    areas = shapely.area(polygons)
    common = shapely.area(shapely.intersection(polygons[pairs[0]], polygons[pairs[1]]))
    return int(np.count_nonzero(common > tol * np.minimum(areas[pairs[0]], areas[pairs[1]])))


# --------------------------------------------------------------------------- design fidelity


def _segments(polylines):
    """Start and end points ``(m, 3)`` of the segments of polylines (a lone point is a zero-length segment)."""
    starts, ends = [], []
    for polyline in polylines:
        polyline = _as3d(np.atleast_2d(np.asarray(polyline, dtype=float)))
        if len(polyline) == 1:
            polyline = np.repeat(polyline, 2, axis=0)
        starts.append(polyline[:-1])
        ends.append(polyline[1:])
    return np.concatenate(starts), np.concatenate(ends)


def _point_segment_distances(points, starts, ends):
    """Exact distances ``(m, c)`` from points ``(m, 3)`` to segments ``(m, c, 3)`` or ``(1, c, 3)``."""
    span = ends - starts
    length2 = _dot(span, span)
    offset = points[:, None, :] - starts
    t = np.clip(_dot(offset, span) / np.where(length2 > 0.0, length2, 1.0), 0.0, 1.0)
    return np.linalg.norm(offset - t[..., None] * span, axis=-1)


def distance_to_polylines(points, polylines, candidates=8):
    """Exact distance from every point to the nearest of a set of polylines.

    The segments with the ``candidates`` nearest midpoints (cKDTree) are
    measured first; a point whose best candidate is not provably the nearest
    segment (it is farther than the next midpoint less the longest
    half-segment) is then measured against every segment whose midpoint
    lies within its best distance plus the longest half-segment (a ball
    query), which holds every segment that could be nearer.

    Parameters
    ----------
    points : (m, 3) float
        Query points.
    polylines : sequence of (k, 3) float
        Polylines (open; repeat the first point to close one).
    candidates : int
        Number of segments measured first.

    Returns
    -------
    (m,) float
        Model units.
    """
    points = _as3d(points)
    starts, ends = _segments(polylines)
    count = min(candidates, len(starts))
    exhaustive = count == len(starts)
    queried = count if exhaustive else count + 1
    tree = cKDTree(0.5 * (starts + ends))
    midpoint_distance, nearest = tree.query(points, k=queried)
    midpoint_distance = np.reshape(midpoint_distance, (len(points), queried))
    nearest = np.reshape(nearest, (len(points), queried))[:, :count]
    best = _point_segment_distances(points, starts[nearest], ends[nearest]).min(axis=1)
    if exhaustive:
        return best
    half = 0.5 * np.linalg.norm(ends - starts, axis=1).max()
    unsure = np.flatnonzero(best > midpoint_distance[:, count] - half)
    if len(unsure):
        balls = tree.query_ball_point(points[unsure], best[unsure] + half)
        owner = np.repeat(unsure, [len(ball) for ball in balls])
        segment = np.concatenate([np.asarray(ball, dtype=int) for ball in balls])
        distance = _point_segment_distances(points[owner], starts[segment][:, None], ends[segment][:, None])
        np.minimum.at(best, owner, distance[:, 0])
    return best


def edge_samples(points, edges, per_edge=EDGE_SAMPLES):
    """Points spread evenly along edges: both ends and ``per_edge - 1`` points between, each vertex once.

    Sampling the edges, not only their ends, measures a long straight edge
    that cuts across a bend of its design curve.

    Parameters
    ----------
    points : (n, 3) float
    edges : (e, 2) int
    per_edge : int
        Sub-segments per edge.

    Returns
    -------
    (v + e (per_edge - 1), 3) float
        The edges' distinct vertices, then the points between.
    """
    edges = np.asarray(edges, dtype=int).reshape(-1, 2)
    t = np.arange(1, per_edge) / per_edge
    start, end = points[edges[:, 0]], points[edges[:, 1]]
    between = start[:, None, :] + t[None, :, None] * (end - start)[:, None, :]
    return np.concatenate([points[np.unique(edges)], between.reshape(-1, points.shape[1])])


def crease_deviation(points, design_polylines, diagonal):
    """Distance of points along the result's creases to the nearest design polyline, relative to ``diagonal``.

    Parameters
    ----------
    points : (m, 3) float
        Points of the result's crease polylines (:func:`edge_samples`).
    design_polylines : sequence of (k, 3) float
        The design crease curves as polylines.
    diagonal : float
        Bounding-box diagonal of the design curves, model units.

    Returns
    -------
    max, rms : float
    """
    distance = distance_to_polylines(points, design_polylines) / diagonal
    return float(distance.max()), float(np.sqrt(np.mean(distance**2)))


def design_coverage(result_polylines, design_polylines, diagonal):
    """How far the worst-covered design curve strays from the result's crease and boundary polylines.

    Parameters
    ----------
    result_polylines : sequence of (k, 3) float
        The result's crease and boundary polylines (two-point segments do).
    design_polylines : sequence of (k, 3) float
        The design crease curves as polylines.
    diagonal : float
        Bounding-box diagonal of the design curves, model units.

    Returns
    -------
    float
        Max over the design curves' points of the distance to the result's
        polylines, divided by ``diagonal``.
    """
    points = np.concatenate([_as3d(np.asarray(curve, dtype=float)) for curve in design_polylines])
    return float(distance_to_polylines(points, result_polylines).max() / diagonal)


def _closed_polylines(curves, closed):
    """The curves as polylines, with the first point repeated at the end of closed rings that lack it."""
    curves = [_as3d(np.asarray(curve, dtype=float)) for curve in curves]
    if not closed:
        return curves
    return [curve if np.array_equal(curve[0], curve[-1]) else np.vstack([curve, curve[:1]]) for curve in curves]


def untouched_strip(design_curves, n_per_curve, closed):
    """The untouched strip mesh's vertices: every design curve divided at equal arc length.

    Parameters
    ----------
    design_curves : sequence of (k, 3) float
        Design polylines in mesh order (a closed ring may or may not repeat its
        first point).
    n_per_curve : int
        Vertices per curve.
    closed : bool
        True for closed rings: ``n_per_curve`` points with no repeated end;
        else points from start to end inclusive.

    Returns
    -------
    (len(design_curves) * n_per_curve, 3) float
        Vertex ``(i, k)`` of curve ``i`` at index ``i * n_per_curve + k``.
    """
    rows = []
    for curve in _closed_polylines(design_curves, closed):
        chord = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(curve, axis=0), axis=1))])
        stations = np.linspace(0.0, chord[-1], n_per_curve + 1 if closed else n_per_curve)[:n_per_curve]
        rows.append(np.column_stack([np.interp(stations, chord, curve[:, c]) for c in range(3)]))
    return np.concatenate(rows)


def untouched_baseline(result):
    """The untouched strip mesh of a result, rebuilt from its design curves.

    Every design curve is divided at equal arc length into as many vertices
    as the result has per curve; the faces are the result's faces (vertex
    ``(i, k)`` is ``i * n_per_curve + k``).

    Parameters
    ----------
    result : compas_curvefold.result.FoldResult
        A result whose vertices are its curves' vertices, curve by curve.

    Returns
    -------
    tuple of ((n, 3) float, (f, k) int) or None
        None when the result has no design curves or its vertex count is not
        a multiple of their number.
    """
    curves = len(result.design_curves)
    vertices = len(result.folded)
    if curves == 0 or vertices % curves:
        return None
    points = untouched_strip(result.design_curves, vertices // curves, result.closed)
    return points, np.asarray(result.faces)


# --------------------------------------------------------------------------- report


def _max(values):
    """Max of an array as a float, 0.0 when empty."""
    return float(np.max(values)) if np.size(values) else 0.0


def _developability(points, faces):
    """Planarity max/RMS and angle-defect max/total of a mesh."""
    planarity = face_planarity(points, faces)
    defects = angle_defects(points, faces)
    defects = defects[~np.isnan(defects)]
    return {
        "planarity_max": _max(planarity),
        "planarity_rms": float(np.sqrt(np.mean(planarity**2))) if planarity.size else 0.0,
        "angle_defect_max": _max(defects),
        "angle_defect_total": float(defects.sum()),
    }


def _fidelity(result):
    """Crease deviation and design coverage figures (None without design curves or edges along them)."""
    along = np.isin(result.edge_kind, ["crease", "boundary"]) & (np.asarray(result.edge_curve) >= 0)
    crease_edges = np.asarray(result.edges).reshape(-1, 2)[along]
    if not len(result.design_curves) or not len(crease_edges):
        return {"crease_deviation_max": None, "crease_deviation_rms": None, "design_coverage_max": None}
    design = _closed_polylines(result.design_curves, result.closed)
    diagonal = _bbox_diagonal(np.concatenate(design))
    folded = _as3d(result.folded)
    deviation_max, deviation_rms = crease_deviation(edge_samples(folded, crease_edges), design, diagonal)
    return {
        "crease_deviation_max": deviation_max,
        "crease_deviation_rms": deviation_rms,
        "design_coverage_max": design_coverage(folded[crease_edges], design, diagonal),
    }


def _baseline_figures(report, baseline):
    """Figures of the untouched strip mesh and the result's gains over it."""
    points, faces = baseline
    figures = _developability(points, faces)
    return {
        "baseline_planarity_max": figures["planarity_max"],
        "planarity_gain": figures["planarity_max"] / max(report["planarity_max"], _TINY),
        "baseline_angle_defect_total": figures["angle_defect_total"],
        "angle_defect_total_ratio": report["angle_defect_total"] / max(figures["angle_defect_total"], _TINY),
    }


def measure(result, baseline=None):
    """The metrics of ``report.json`` (DESIGN.md §4) measured on a result.

    Parameters
    ----------
    result : compas_curvefold.result.FoldResult
        The folded mesh, its flat pattern, edges and design curves.
    baseline : tuple of ((n, 3) float, (f, k) int), optional
        The untouched strip mesh at the same divisions (see
        :func:`untouched_strip`), to judge developability against.

    Returns
    -------
    dict
        ``vertices``, ``faces``, ``planarity_max``, ``planarity_rms``,
        ``angle_defect_max`` (radians), ``angle_defect_total`` (sum of
        ``|defect|``, radians), ``edge_length_drift_max``, ``flatness_max``,
        ``flat_overlaps``, ``flat_clockwise_faces``, ``crease_deviation_max``,
        ``crease_deviation_rms``, ``design_coverage_max`` (None without design
        curves), ``fold_angle_error_max`` (degrees, recomputed dihedral vs
        stored ``fold_angle``), ``assignment_errors``; with ``baseline`` also
        ``baseline_planarity_max``, ``planarity_gain``,
        ``baseline_angle_defect_total`` and ``angle_defect_total_ratio``.
        Plain Python ints and floats.
    """
    folded = _as3d(result.folded)
    faces = np.asarray(result.faces)
    edges = np.asarray(result.edges).reshape(-1, 2)
    edge_faces = edge_faces_for(faces, edges)
    inner = np.all(edge_faces >= 0, axis=1)
    computed = fold_angles(folded, faces, edges, edge_faces)
    stored = np.asarray(result.fold_angle, dtype=float)
    report = {"vertices": int(len(folded)), "faces": int(len(faces))}
    report.update(_developability(folded, faces))
    report["edge_length_drift_max"] = _max(edge_length_drift(folded, result.flat, edges))
    report["flatness_max"] = flatness(result.flat, result.diagonal)
    report["flat_overlaps"] = flat_overlaps(result.flat, faces)
    report["flat_clockwise_faces"] = clockwise_faces(result.flat, faces)
    report.update(_fidelity(result))
    report["fold_angle_error_max"] = _max(np.abs(computed - stored)[inner])
    report["assignment_errors"] = assignment_errors(folded, faces, edges, edge_faces, result.assignment, stored)
    if baseline is not None:
        report.update(_baseline_figures(report, baseline))
    return report


def check_limits(report, mode):
    """The figures of a report that fail the limits of a mode.

    Parameters
    ----------
    report : dict
        As from :func:`measure`.
    mode : str
        ``"kangaroo"`` or ``"exact"`` (a key of :data:`LIMITS`).

    Returns
    -------
    list of str
        One line per failure, such as ``"planarity_gain 2.1 < 3"``; empty when
        the report passes. A figure that is absent or None (no baseline, no
        design curves) is not judged; NaN fails.
    """
    if mode not in LIMITS:
        raise InputError(f"unknown mode {mode!r}; use one of {', '.join(sorted(LIMITS))}")
    failures = []
    for key, (operator, limit) in LIMITS[mode].items():
        value = report.get(key)
        if value is None or _PASSES[operator](value, limit):
            continue
        failures.append(f"{key} {value:.3g} {_NEGATION[operator]} {limit:g}")
    return failures


__all__ = [
    "LIMITS",
    "angle_defects",
    "assign_mountain_valley",
    "assignment_errors",
    "boundary_vertices",
    "check_limits",
    "clockwise_faces",
    "corner_angle_sums",
    "crease_deviation",
    "edge_samples",
    "design_coverage",
    "distance_to_polylines",
    "edge_faces_for",
    "edge_length_drift",
    "edge_lengths",
    "edges_from_faces",
    "face_areas_signed",
    "face_normals",
    "face_planarity",
    "flat_overlaps",
    "flatness",
    "fold_angles",
    "measure",
    "untouched_baseline",
    "untouched_strip",
]
