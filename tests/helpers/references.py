"""Meshes whose harness figures are known in closed form: a cylinder strip, a reflected curved fold, hinges, a cube."""

import math

import numpy as np

from compas_curvefold import metrics
from compas_curvefold.pipeline.fold import FoldResult

MIRROR_POINT = np.array([0.0, 0.0, 1.5])
MIRROR_NORMAL = np.array([0.25, 0.9, 0.8]) / np.linalg.norm([0.25, 0.9, 0.8])


def grid_faces(rows, columns, closed=False):
    """Quads of a rows x columns vertex grid, vertex (i, j) = i * columns + j, counter-clockwise in (j, i)."""
    spans = columns if closed else columns - 1
    i, j = np.meshgrid(np.arange(rows - 1), np.arange(spans), indexing="ij")
    i, j = i.ravel(), j.ravel()
    jn = (j + 1) % columns
    return np.column_stack([i * columns + j, i * columns + jn, (i + 1) * columns + jn, (i + 1) * columns + j])


def brute_edges(faces):
    """Edges and their faces by a plain loop over the faces (reference for edges_from_faces)."""
    index, edges, sides = {}, [], []
    for f, face in enumerate(faces.tolist()):
        for a, b in zip(face, face[1:] + face[:1]):
            key = frozenset((a, b))
            if key in index:
                sides[index[key]][1] = f
            else:
                index[key] = len(edges)
                edges.append([a, b])
                sides.append([f, -1])
    return np.array(edges), np.array(sides)


def kinds_and_curves(edges, edge_faces, columns):
    """Edge kind and curve index of a grid mesh whose curves are its rows."""
    row = edges // columns
    along = row[:, 0] == row[:, 1]
    boundary = edge_faces[:, 1] < 0
    kind = np.where(boundary, "boundary", np.where(along, "crease", "ruling"))
    return kind, np.where(along, row[:, 0], -1)


def make_result(folded, flat, faces, columns, design_curves, fold_angle=None, closed=False):
    """A FoldResult of a grid mesh, fold angles measured on the folded mesh unless given."""
    edges, edge_faces = brute_edges(faces)
    kind, curve = kinds_and_curves(edges, edge_faces, columns)
    if fold_angle is None:
        fold_angle = metrics.fold_angles(folded, faces, edges, edge_faces)
    return FoldResult(
        folded=folded,
        flat=flat,
        faces=faces,
        edges=edges,
        edge_kind=kind,
        fold_angle=fold_angle,
        assignment=metrics.assign_mountain_valley(fold_angle, kind),
        edge_curve=curve,
        design_curves=design_curves,
        closed=closed,
        report={"mode": "exact"},
    )


def cylinder_strip(radius=1.0, sweep=1.6, columns=9, rows=3, length=2.0, dense=8):
    """Quad strip on the cylinder x^2 + (z - r)^2 = r^2 (axis along y), bending towards +z."""
    phi = np.linspace(-sweep / 2, sweep / 2, columns)
    y = np.linspace(0.0, length, rows)
    fine = np.linspace(-sweep / 2, sweep / 2, dense * (columns - 1) + 1)
    chord = 2 * radius * math.sin(sweep / (columns - 1) / 2)
    yy, pp = np.meshgrid(y, phi, indexing="ij")
    folded = np.column_stack([radius * np.sin(pp.ravel()), yy.ravel(), radius * (1 - np.cos(pp.ravel()))])
    flat = np.column_stack([np.tile(np.arange(columns) * chord, rows), yy.ravel()])
    design = [np.column_stack([radius * np.sin(fine), np.full_like(fine, yi), radius * (1 - np.cos(fine))]) for yi in y]
    return folded, flat, grid_faces(rows, columns), design


def base_curve(t):
    """Cross-section of the general cylinder, in the xy-plane."""
    return np.column_stack([np.sin(t), 0.6 * np.cos(1.3 * t), np.zeros_like(t)])


def reflect(points):
    """Mirror points in the plane through MIRROR_POINT with normal MIRROR_NORMAL."""
    return points - 2 * np.outer((points - MIRROR_POINT) @ MIRROR_NORMAL, MIRROR_NORMAL)


def crease_height(xy):
    """Height at which the vertical generator through xy meets the mirror plane."""
    m = MIRROR_NORMAL
    return MIRROR_POINT[2] - (m[0] * (xy[:, 0] - MIRROR_POINT[0]) + m[1] * (xy[:, 1] - MIRROR_POINT[1])) / m[2]


def reflected_rows(t, above=0.5):
    """Bottom, crease and top rows of the reflected fold over parameters t: folded and flat."""
    base = base_curve(t)
    h = crease_height(base)
    bottom, crease = base, base + np.outer(h, [0, 0, 1])
    top = reflect(base + np.outer(h + above, [0, 0, 1]))
    u = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(base, axis=0), axis=1))])
    flat = [np.column_stack([u, v]) for v in (np.zeros_like(h), h, h + above)]
    return [bottom, crease, top], flat


def reflected_fold(columns=13, dense=6):
    """The reflection curved fold: three curves (bottom boundary, crease, top boundary) of ``columns`` vertices."""
    rows, flat = reflected_rows(np.linspace(-1.0, 1.0, columns))
    design, _ = reflected_rows(np.linspace(-1.0, 1.0, dense * (columns - 1) + 1))
    return np.concatenate(rows), np.concatenate(flat), grid_faces(3, columns), design


def rotation(quaternion):
    """Rotation matrix of a (not necessarily unit) quaternion."""
    w, x, y, z = np.asarray(quaternion) / np.linalg.norm(quaternion)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def hinge(theta):
    """Two unit squares hinged on (0,0)-(0,1); the left one (x < 0) turned about +y by theta (lifted if theta > 0)."""
    flat = np.array([[0, 0], [0, 1], [-1, 0], [-1, 1], [1, 0], [1, 1]], dtype=float)
    folded = np.column_stack([flat, np.zeros(6)])
    folded[[2, 3]] = [[-math.cos(theta), 0, math.sin(theta)], [-math.cos(theta), 1, math.sin(theta)]]
    faces = np.array([[2, 0, 1, 3], [0, 4, 5, 1]])
    return folded, flat, faces


def cube():
    """The closed unit cube, faces oriented outwards."""
    points = np.array([[x, y, z] for z in (0, 1) for y in (0, 1) for x in (0, 1)], dtype=float)
    faces = np.array([[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]])
    return points, faces


def cylinder_result():
    folded, flat, faces, design = cylinder_strip()
    edges, edge_faces = brute_edges(faces)
    kind, _ = kinds_and_curves(edges, edge_faces, 9)
    step = math.degrees(1.6 / 8)
    return make_result(folded, flat, faces, 9, design, fold_angle=np.where(kind == "ruling", step, 0.0))


def reflected_result():
    folded, flat, faces, design = reflected_fold()
    return make_result(folded, flat, faces, 13, design)
