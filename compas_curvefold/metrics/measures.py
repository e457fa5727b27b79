"""Discrete developability and isometry measures of a mesh, on plain arrays.

``points`` are ``(n, 3)`` (or ``(n, 2)``, read as ``z = 0``) floats in model
units, ``faces`` an ``(f, k)`` int array (``k = 3`` or ``4``), ``edges`` an
``(e, 2)`` int array.  Conventions follow DESIGN.md §3:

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
"""

import numpy as np
import shapely

from compas_curvefold.geometry.vectors import as3d
from compas_curvefold.geometry.vectors import cross_rows
from compas_curvefold.geometry.vectors import dot_rows
from compas_curvefold.mesh.topology import boundary_vertices
from compas_curvefold.mesh.topology import edge_wings
from compas_curvefold.mesh.topology import face_areas_signed

# A computed fold angle smaller than this (degrees) carries no trustworthy sign.
_SIGN_THRESHOLD = 1e-4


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
    points = as3d(points)
    faces = np.asarray(faces)
    corners = points[faces]
    to_next = np.roll(corners, -1, axis=1) - corners
    to_prev = np.roll(corners, 1, axis=1) - corners
    sine = np.linalg.norm(np.cross(to_next, to_prev), axis=-1)
    cosine = dot_rows(to_next, to_prev)
    angles = np.arctan2(sine, cosine)
    return np.bincount(faces.ravel(), weights=angles.ravel(), minlength=len(points))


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
    corners = as3d(points)[np.asarray(faces)]
    centred = corners - corners.mean(axis=1, keepdims=True)
    normals = np.linalg.svd(centred)[2][:, -1, :]
    distance = np.abs(dot_rows(centred, normals[:, None, :])).max(axis=1)
    k = corners.shape[1]
    diagonal = np.linalg.norm(corners - np.roll(corners, -(k // 2), axis=1), axis=-1).mean(axis=1)
    return distance / diagonal


def clockwise_faces(flat, faces):
    """Number of faces of a flat pattern that are not counter-clockwise (signed area <= 0)."""
    return int(np.count_nonzero(face_areas_signed(flat, faces) <= 0.0))


def fold_angles(points, faces, edges, edge_faces):
    """Signed fold angle of every edge, FOLD convention, measured edge-locally (module docstring).

    The faces' normals are those of the two triangles at the edge
    (:func:`~compas_curvefold.mesh.topology.edge_wings`), so a warped quad
    cannot hide the sense of a fold; the angle is minus the dihedral of
    :func:`dihedral_angles` (the exact solver's, so one convention holds for
    the harness, the FOLD file and the solve).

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
    points = as3d(points)
    edges = np.asarray(edges).reshape(-1, 2)
    wings, inner = edge_wings(faces, edges, edge_faces)
    angles = np.zeros(len(edges))
    angles[inner] = -np.degrees(dihedral_angles(points, *wings)[0])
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
        ``"B"`` on boundary edges; on crease edges ``"F"`` where ``|angle|`` is
        below :data:`FLAT_BELOW` (a sense that small is sign noise, DESIGN.md
        §3), else ``"V"`` (angle > 0) or ``"M"`` (angle < 0); rulings keep
        ``"M"`` / ``"V"`` with their small true angle (so the pattern refolds
        from its angles), ``"F"`` only at exactly 0.
    """
    fold_angle = np.asarray(fold_angle, dtype=float)
    edge_kind = np.asarray(edge_kind)
    folded = np.where(fold_angle > 0.0, "V", np.where(fold_angle < 0.0, "M", "F"))
    folded = np.where((edge_kind == "crease") & (np.abs(fold_angle) < FLAT_BELOW), "F", folded)
    return np.where(edge_kind == "boundary", "B", folded)


def edge_lengths(points, edges):
    """Length of every edge, model units, ``(e,)``."""
    points = as3d(points)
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


_TINY = 1e-300


def _rowdot(a, b):
    """Row-wise dot products of (m, 3) arrays by ``einsum`` (the exact solver's Jacobians are built on these values)."""
    return np.einsum("ij,ij->i", a, b)


def dihedral_angles(x, a, b, c, d):
    """Signed dihedral angles (m,) at edges a -> b between triangles (a, b, c) and (b, a, d), with gradients.

    The angle is the turn, about ``b - a``, from the normal ``n1 = e x (c - a)``
    to ``n2 = (d - a) x e`` (``e = b - a``): zero when the four points are
    coplanar with c and d on opposite sides of the edge.  Its gradients are
    ``-|e| n1 / |n1|^2`` in c, ``-|e| n2 / |n2|^2`` in d and, in a and b, the
    combinations of those two fixed by the feet of c and d on the edge.

    Returns
    -------
    angle : (m,) float
        Radians in (-pi, pi].
    gradients : tuple of four (m, 3) float
        With respect to a, b, c and d.
    """
    e = x[b] - x[a]
    n1, n2 = cross_rows(e, x[c] - x[a]), cross_rows(x[d] - x[a], e)
    length2 = _rowdot(e, e)
    length = np.sqrt(length2)
    angle = np.arctan2(_rowdot(cross_rows(n1, n2), e) / np.maximum(length, _TINY), _rowdot(n1, n2))
    grad_c = -(length / np.maximum(_rowdot(n1, n1), _TINY))[:, None] * n1
    grad_d = -(length / np.maximum(_rowdot(n2, n2), _TINY))[:, None] * n2
    foot_c = _rowdot(x[c] - x[a], e) / np.maximum(length2, _TINY)
    foot_d = _rowdot(x[d] - x[a], e) / np.maximum(length2, _TINY)
    grad_b = -(foot_c[:, None] * grad_c + foot_d[:, None] * grad_d)
    grad_a = -(grad_c + grad_d + grad_b)
    return angle, (grad_a, grad_b, grad_c, grad_d)


FLAT_BELOW = 0.5
"""Degrees: a fold smaller than this carries no trustworthy sense (assignment ``F``)."""


UNFOLDED_BELOW = 1.0
"""Degrees: a crease edge folded less than this counts as unfolded (DESIGN.md §4)."""


def _interior_crease_mask(edge_kind, edge_curve, curves_count):
    edge_curve = np.asarray(edge_curve)
    return (np.asarray(edge_kind) == "crease") & (edge_curve >= 1) & (edge_curve <= curves_count - 2)


def crease_folds(fold_angle, edge_kind, edge_curve, curves_count, flat_below=FLAT_BELOW):
    """How much every interior crease folds.

    Parameters
    ----------
    fold_angle : (e,) float
        Degrees, FOLD convention.
    edge_kind : (e,) str
    edge_curve : (e,) int
        Design curve of every edge along a curve, -1 across strips.
    curves_count : int
        Number of design curves ``m``; curves ``1 .. m - 2`` are the interior creases
        (0 and ``m - 1`` are the sheet's boundary).
    flat_below : float
        Degrees; edges below it count in ``flat_fraction`` (as ``F`` of
        :func:`assign_creases`).

    Returns
    -------
    list of dict
        One per interior crease, in curve order: ``curve`` (int), ``edges`` (int),
        ``min``, ``median``, ``max`` (of ``|fold|``, degrees), ``mountain_fraction``,
        ``valley_fraction``, ``flat_fraction`` (fractions of the crease's edges; they
        sum to 1). A crease with no edges gets None figures.
    """
    fold_angle = np.asarray(fold_angle, dtype=float)
    edge_curve = np.asarray(edge_curve)
    mask = _interior_crease_mask(edge_kind, edge_curve, curves_count)
    out = []
    for curve in range(1, curves_count - 1):
        angles = fold_angle[mask & (edge_curve == curve)]
        if not angles.size:
            empty = dict.fromkeys(("min", "median", "max", "mountain_fraction", "valley_fraction", "flat_fraction"))
            out.append({"curve": curve, "edges": 0, **empty})
            continue
        size = np.abs(angles)
        flat = size < flat_below
        out.append(
            {
                "curve": curve,
                "edges": int(angles.size),
                "min": float(size.min()),
                "median": float(np.median(size)),
                "max": float(size.max()),
                "mountain_fraction": float(np.mean(~flat & (angles < 0.0))),
                "valley_fraction": float(np.mean(~flat & (angles > 0.0))),
                "flat_fraction": float(np.mean(flat)),
            }
        )
    return out


def unfolded_crease_fraction(fold_angle, edge_kind, edge_curve, curves_count, below=UNFOLDED_BELOW):
    """Fraction of the interior crease edges folded less than ``below`` degrees.

    Parameters
    ----------
    fold_angle : (e,) float
        Degrees.
    edge_kind : (e,) str
    edge_curve : (e,) int
    curves_count : int
        Number of design curves (interior creases are ``1 .. m - 2``).
    below : float
        Degrees.

    Returns
    -------
    float or None
        1.0 for a flat sheet; None when there is no interior crease edge.
    """
    mask = _interior_crease_mask(edge_kind, edge_curve, curves_count)
    if not mask.any():
        return None
    return float(np.mean(np.abs(np.asarray(fold_angle, dtype=float)[mask]) < below))
