"""The flat pattern as drawing primitives, shared by the SVG, DXF, sheet and .3dm writers.

A :class:`~compas_curvefold.pipeline.fold.FoldResult` stores its pattern as edges.
Writers need it as a maker reads it: closed boundary loops (the outer loop and,
for ring patterns, the hole), each crease curve as one polyline per
mountain/valley run, and the rulings.  All functions here work on vertex
indices; the caller picks the coordinates (flat or folded) and the scale.
"""

from collections import defaultdict
from dataclasses import dataclass

import numpy as np

from compas_curvefold.errors import InputError
from compas_curvefold.metrics.fidelity import distance_to_polylines
from compas_curvefold.metrics.limits import LIMITS

UNITS_TO_MM = {
    "Meters": 1000.0,
    "Millimeters": 1.0,
    "Centimeters": 10.0,
    "Inches": 25.4,
    "Feet": 304.8,
}


@dataclass
class CreaseRun:
    """A stretch of one crease curve with one mountain/valley assignment.

    Attributes
    ----------
    curve : int
        Index of the design curve (``FoldResult.edge_curve``).
    assignment : str
        ``"M"``, ``"V"`` or ``"F"`` (a crease that stays flat).
    vertices : (k + 1,) int
        Vertex indices along the run, in order (first repeated last when ``closed``).
    edges : (k,) int
        Edge indices, ``edges[i]`` joins ``vertices[i]`` and ``vertices[i + 1]``.
    closed : bool
        True when the run is a whole closed crease ring.
    """

    curve: int
    assignment: str
    vertices: np.ndarray
    edges: np.ndarray
    closed: bool = False


def mm_per_unit(result, scale=1.0, units_to_mm=None):
    """Millimetres on paper per model unit.

    Parameters
    ----------
    result : FoldResult
    scale : float
        Model scale, e.g. ``1 / 20`` for a 1:20 model.
    units_to_mm : float, optional
        Millimetres per model unit; by default from ``result.units``.

    Returns
    -------
    float
    """
    if not np.isfinite(scale) or scale <= 0:
        raise InputError(f"scale {scale!r} is not a positive number; pass e.g. 1 for full size or 0.05 for 1:20")
    if units_to_mm is None:
        if result.units not in UNITS_TO_MM:
            known = ", ".join(sorted(UNITS_TO_MM))
            raise InputError(
                f"model units {result.units!r} have no millimetre factor; use one of {known} or pass units_to_mm"
            )
        units_to_mm = UNITS_TO_MM[result.units]
    if not np.isfinite(units_to_mm) or units_to_mm <= 0:
        raise InputError(f"units_to_mm {units_to_mm!r} is not a positive number; pass millimetres per model unit")
    return float(units_to_mm) * float(scale)


def chain_edges(edges):
    """Order edges that form disjoint paths and cycles into vertex chains.

    Parameters
    ----------
    edges : (e, 2) int
        Vertex pairs; every vertex is on at most two of them.

    Returns
    -------
    list of (vertices, edge_order, closed)
        ``vertices`` (k + 1,) int, ``edge_order`` (k,) int indices into ``edges``;
        a closed chain repeats its first vertex last.  Paths start at their end
        vertex with the lower index; cycles at their lowest vertex.
    """
    edges = np.asarray(edges, dtype=int).reshape(-1, 2)
    incident = defaultdict(list)
    for index, (a, b) in enumerate(edges):
        incident[int(a)].append(index)
        incident[int(b)].append(index)
    if any(len(around) > 2 for around in incident.values()):
        raise ValueError("edges branch: a vertex is on more than two of them")
    used = np.zeros(len(edges), dtype=bool)
    ends = sorted(v for v, around in incident.items() if len(around) == 1)
    chains = []
    for start in ends + sorted(incident):
        if all(used[e] for e in incident[start]):
            continue
        chains.append(_walk(start, edges, incident, used))
    return chains


def _walk(start, edges, incident, used):
    """Follow unused edges from ``start`` until the chain ends or closes."""
    vertices = [start]
    order = []
    current = start
    while True:
        free = [e for e in incident[current] if not used[e]]
        if not free:
            break
        edge = free[0]
        used[edge] = True
        a, b = edges[edge]
        current = int(b) if int(a) == current else int(a)
        vertices.append(current)
        order.append(edge)
        if current == start:
            break
    closed = len(order) > 1 and vertices[-1] == vertices[0]
    return np.array(vertices, dtype=int), np.array(order, dtype=int), closed


def signed_area(points):
    """Signed area of a closed polygon, positive when counter-clockwise.

    Parameters
    ----------
    points : (k, 2) float
        Polygon corners, first not repeated (a repeated last corner adds nothing).
    """
    x, y = np.asarray(points, dtype=float)[:, :2].T
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def boundary_loops(result, edge_mask=None):
    """The pattern's boundary as closed loops, the largest (outer) first.

    Parameters
    ----------
    result : FoldResult
    edge_mask : (e,) bool, optional
        Edges to use; by default the edges of kind ``"boundary"``.

    Returns
    -------
    list of (k + 1,) int
        Vertex loops, first vertex repeated last; the outer loop
        counter-clockwise in the flat frame, holes clockwise.
    """
    if edge_mask is None:
        edge_mask = np.asarray(result.edge_kind) == "boundary"
    loops = [vertices for vertices, _, closed in chain_edges(result.edges[edge_mask]) if closed]
    loops.sort(key=lambda loop: -abs(signed_area(result.flat[loop[:-1]])))
    oriented = []
    for number, loop in enumerate(loops):
        ccw = signed_area(result.flat[loop[:-1]]) > 0
        oriented.append(loop if ccw == (number == 0) else loop[::-1])
    return oriented


def crease_runs(result, edge_mask=None):
    """Every crease curve as polylines, split where the mountain/valley assignment changes.

    Parameters
    ----------
    result : FoldResult
    edge_mask : (e,) bool, optional
        Restrict to these edges (e.g. one sheet's piece); a curve broken by the
        mask gives one run per remaining stretch.

    Returns
    -------
    list of CreaseRun
        By curve index, then along the curve.
    """
    kind = np.asarray(result.edge_kind)
    mask = kind == "crease"
    if edge_mask is not None:
        mask &= edge_mask
    runs = []
    for curve in np.unique(result.edge_curve[mask]):
        members = np.flatnonzero(mask & (result.edge_curve == curve))
        for vertices, order, closed in chain_edges(result.edges[members]):
            runs.extend(_split_runs(int(curve), vertices, members[order], closed, result.assignment))
    return runs


def _split_runs(curve, vertices, edges, closed, assignment):
    """Cut one chain of crease edges into runs of equal assignment."""
    labels = np.asarray(assignment)[edges]
    changes = np.flatnonzero(labels[1:] != labels[:-1]) + 1
    if closed and len(changes) == 0:
        return [CreaseRun(curve, str(labels[0]), vertices, edges, closed=True)]
    if closed:
        shift = int(changes[0])
        edges = np.roll(edges, -shift)
        labels = np.roll(labels, -shift)
        vertices = np.append(np.roll(vertices[:-1], -shift), np.roll(vertices[:-1], -shift)[0])
        changes = np.flatnonzero(labels[1:] != labels[:-1]) + 1
    bounds = np.concatenate([[0], changes, [len(edges)]])
    return [
        CreaseRun(curve, str(labels[start]), vertices[start : stop + 1], edges[start:stop])
        for start, stop in zip(bounds[:-1], bounds[1:])
    ]


def ruling_edges(result):
    """Indices of the interior rulings (edges of kind ``"ruling"``), (r,) int."""
    return np.flatnonzero(np.asarray(result.edge_kind) == "ruling")


def face_edges(result):
    """Edge index of every face side, ``(f, 4)`` int: side j runs from corner j to corner j + 1."""
    faces = np.asarray(result.faces, dtype=int)
    pairs = np.stack([faces, np.roll(faces, -1, axis=1)], axis=-1).reshape(-1, 2)
    n = len(result.flat)
    keys = _pair_keys(pairs, n)
    edge_keys = _pair_keys(result.edges, n)
    order = np.argsort(edge_keys)
    position = np.searchsorted(edge_keys[order], keys)
    position = np.clip(position, 0, len(order) - 1)
    found = edge_keys[order][position] == keys
    if not np.all(found):
        raise InputError("a face side is missing from the result's edges; rebuild the result from a consistent mesh")
    return order[position].reshape(faces.shape)


def _pair_keys(pairs, n):
    """One integer per unordered vertex pair (e, 2) -> (e,)."""
    return np.minimum(pairs[:, 0], pairs[:, 1]) * n + np.maximum(pairs[:, 0], pairs[:, 1])


def fold_angle_summary(result, edges):
    """Mean, minimum and maximum fold angle (degrees) of some edges.

    Parameters
    ----------
    result : FoldResult
    edges : (k,) int

    Returns
    -------
    dict of str -> float
        Keys ``mean``, ``min``, ``max``.
    """
    angles = np.asarray(result.fold_angle, dtype=float)[edges]
    return {"mean": float(angles.mean()), "min": float(angles.min()), "max": float(angles.max())}


def scale_text(scale):
    """A model scale as drawings write it: ``1:20`` for 0.05, ``1:1`` for 1, ``2:1`` for 2."""
    if scale >= 1:
        return f"{scale:g}:1"
    return f"1:{1 / scale:g}"


def flat_extent(points):
    """Lower corner and size of the bounding box of 2D points: ``((xmin, ymin), (w, h))``."""
    points = np.asarray(points, dtype=float)
    low = points.min(axis=0)
    return low, points.max(axis=0) - low


FIDELITY_RAMP = np.array([[26, 152, 80], [254, 224, 139], [215, 48, 39]], dtype=float)
"""Colours of a fidelity map, RGB 0-255: on target (green), half the tolerance (yellow), at or past it (red)."""


def vertex_fidelity(result):
    """Distance of every folded vertex from the target surface, or from the design curves when there is none.

    Parameters
    ----------
    result : FoldResult

    Returns
    -------
    distances : (n,) float
        Model units.
    against : str
        ``"target surface"`` or ``"design curves"``.
    """
    points = np.asarray(result.folded, dtype=float)
    if result.surface is not None:
        nearest = result.surface.points(result.surface.closest_uv(points))
        return np.linalg.norm(points - nearest, axis=1), "target surface"
    curves = [np.asarray(c, dtype=float) for c in result.design_curves]
    if result.closed:
        curves = [np.vstack([c, c[:1]]) for c in curves]
    return distance_to_polylines(points, curves), "design curves"


def fidelity_tolerance(result):
    """The distance a fidelity map saturates at, model units: the mode's ``crease_deviation_max`` limit x diagonal."""
    mode = result.report.get("mode", "exact")
    return LIMITS.get(mode, LIMITS["exact"])["crease_deviation_max"][1] * result.diagonal


def fidelity_colours(distances, tolerance):
    """RGB colours (n, 3) uint8 of distances on :data:`FIDELITY_RAMP`, 0 -> green, ``tolerance`` and past -> red."""
    t = np.clip(np.asarray(distances, dtype=float) / tolerance, 0.0, 1.0) * (len(FIDELITY_RAMP) - 1)
    low = np.minimum(t.astype(int), len(FIDELITY_RAMP) - 2)
    weight = (t - low)[:, None]
    return np.rint(FIDELITY_RAMP[low] * (1 - weight) + FIDELITY_RAMP[low + 1] * weight).astype(np.uint8)


def flat_placement(result):
    """The rotation and shift that lay the flat pattern beside the folded model, in the model's orientation.

    The rotation (proper, so the pattern is still seen from +z) best aligns
    the flat vertices with the folded ones seen from above (2D Kabsch); the
    shift then puts the pattern one margin (a tenth of the folded diagonal)
    past the folded model in +x, aligned with its lowest y.

    Returns
    -------
    rotation : (2, 2) float
    offset : (2,) float
        Model units: a flat point p is drawn at ``rotation @ p + offset``.
    """
    flat = np.asarray(result.flat, dtype=float)
    plan = np.asarray(result.folded, dtype=float)[:, :2]
    a, b = flat - flat.mean(axis=0), plan - plan.mean(axis=0)
    u, _, vt = np.linalg.svd(b.T @ a)
    rotation = u @ np.diag([1.0, np.sign(np.linalg.det(u @ vt))]) @ vt
    turned = flat @ rotation.T
    margin = 0.1 * result.diagonal
    offset = np.array(
        [plan[:, 0].max() + margin - turned[:, 0].min(), plan[:, 1].min() - turned[:, 1].min()], dtype=float
    )
    return rotation, offset
