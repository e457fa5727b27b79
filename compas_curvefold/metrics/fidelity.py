"""Fidelity of a result to its design: crease deviation, design coverage, distances to polylines.

Relative figures are fractions of the design curves' bounding-box diagonal.
"""

import numpy as np
from scipy.spatial import cKDTree

from compas_curvefold.geometry.vectors import as3d
from compas_curvefold.geometry.vectors import dot_rows

# Sub-segments per crease edge at which crease deviation is measured.
EDGE_SAMPLES = 4


def _segments(polylines):
    """Start and end points ``(m, 3)`` of the segments of polylines (a lone point is a zero-length segment)."""
    starts, ends = [], []
    for polyline in polylines:
        polyline = as3d(np.atleast_2d(np.asarray(polyline, dtype=float)))
        if len(polyline) == 1:
            polyline = np.repeat(polyline, 2, axis=0)
        starts.append(polyline[:-1])
        ends.append(polyline[1:])
    return np.concatenate(starts), np.concatenate(ends)


def _point_segment_distances(points, starts, ends):
    """Exact distances ``(m, c)`` from points ``(m, 3)`` to segments ``(m, c, 3)`` or ``(1, c, 3)``."""
    span = ends - starts
    length2 = dot_rows(span, span)
    offset = points[:, None, :] - starts
    t = np.clip(dot_rows(offset, span) / np.where(length2 > 0.0, length2, 1.0), 0.0, 1.0)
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
    points = as3d(points)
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
    points = np.concatenate([as3d(np.asarray(curve, dtype=float)) for curve in design_polylines])
    return float(distance_to_polylines(points, result_polylines).max() / diagonal)


def _closed_polylines(curves, closed):
    """The curves as polylines, with the first point repeated at the end of closed rings that lack it."""
    curves = [as3d(np.asarray(curve, dtype=float)) for curve in curves]
    if not closed:
        return curves
    return [curve if np.array_equal(curve[0], curve[-1]) else np.vstack([curve, curve[:1]]) for curve in curves]
