"""Faces of a folded sheet that pass through each other: an oriented-bounding-box tree and a triangle test.

A pair counts when two faces that share no vertex cross in 3D (an edge of
one triangle pierces the other); faces that only touch along coincident
edges do not.  Faces are fan-triangulated from their first corner.
"""

import numpy as np

from compas_curvefold.geometry.vectors import as3d
from compas_curvefold.geometry.vectors import bbox_diagonal
from compas_curvefold.geometry.vectors import dot_rows


def _fan_triangles(faces):
    """Fan triangulation ``(f (k - 2), 3)`` of faces ``(f, k)`` and the face of every triangle."""
    faces = np.asarray(faces)
    f, k = faces.shape
    i = np.arange(1, k - 1)
    triangles = np.stack([np.repeat(faces[:, :1], k - 2, axis=1), faces[:, i], faces[:, i + 1]], axis=-1)
    return triangles.reshape(-1, 3), np.repeat(np.arange(f), k - 2)


def _segments_pierce(p, q, a, b, c, eps):
    """Whether segments pq ``(m, 3)`` cross triangles abc ``(m, 3)`` through their interiors (Möller-Trumbore).

    Strict: the crossing must lie more than ``eps`` (relative) inside the segment
    and the triangle; a segment in the triangle's plane does not count.
    """
    d = q - p
    e1, e2 = b - a, c - a
    h = np.cross(d, e2)
    det = dot_rows(e1, h)
    scale = np.linalg.norm(d, axis=1) * np.linalg.norm(e1, axis=1) * np.linalg.norm(e2, axis=1)
    ok = np.abs(det) > eps * scale
    inv = 1.0 / np.where(ok, det, 1.0)
    s = p - a
    u = inv * dot_rows(s, h)
    r = np.cross(s, e1)
    v = inv * dot_rows(d, r)
    t = inv * dot_rows(e2, r)
    return ok & (u > eps) & (v > eps) & (u + v < 1.0 - eps) & (t > eps) & (t < 1.0 - eps)


def _strictly_one_side(tri_points, plane_points):
    """Whether all corners of triangles ``(m, 3, 3)`` lie strictly on one side of the planes of ``(m, 3, 3)``."""
    a = plane_points[:, 0]
    normal = np.cross(plane_points[:, 1] - a, plane_points[:, 2] - a)
    side = dot_rows(tri_points - a[:, None, :], normal[:, None, :])
    return np.all(side > 0.0, axis=1) | np.all(side < 0.0, axis=1)


def _ranges(starts, sizes):
    """Concatenated ``arange(start, start + size)`` of many ranges, and the range of every entry."""
    owner = np.repeat(np.arange(len(sizes)), sizes)
    offset = np.arange(int(sizes.sum())) - np.repeat(np.cumsum(sizes) - sizes, sizes)
    return np.repeat(starts, sizes) + offset, owner


def _principal_axes(points, owner, count):
    """Mean ``(c, 3)`` and eigenvectors ``(c, 3, 3)`` (columns, ascending) of the points of every group."""
    weight = np.bincount(owner, minlength=count).astype(float)
    mean = np.column_stack([np.bincount(owner, points[:, c], minlength=count) for c in range(3)]) / weight[:, None]
    d = points - mean[owner]
    cov = np.empty((count, 3, 3))
    for r in range(3):
        for c in range(r, 3):
            cov[:, r, c] = cov[:, c, r] = np.bincount(owner, d[:, r] * d[:, c], minlength=count)
    return mean, np.linalg.eigh(cov)[1]


def _obb_tree(corners):
    """A binary tree of oriented bounding boxes over polygons ``(t, k, 3)`` (their corners).

    Built level by level: every node with more than one polygon is split at the
    median of its polygons' centroids along their principal axis. Every node holds
    the polygons ``order[start:end]``; its box has the principal axes of its corners.

    Returns
    -------
    order : (t,) int
    start, end, child : (m,) int
        Node ranges; ``child`` is the first of two children (the second is
        ``child + 1``), -1 on a leaf.
    centre, axes, half : (m, 3), (m, 3, 3), (m, 3) float
        Box centre, axes as rows, half extents.
    """
    t, k = corners.shape[:2]
    centroid = corners.mean(axis=1)
    order = np.arange(t)
    start, end, child = [np.array([0])], [np.array([t])], []
    level = np.array([0])
    level_start, level_end, count = np.array([0]), np.array([t]), 1
    while True:
        split = level_end - level_start > 1
        child_level = np.full(len(level), -1)
        if not split.any():
            child.append(child_level)
            break
        s, e = level_start[split], level_end[split]
        members, owner = _ranges(s, e - s)
        triangles = order[members]
        _, vectors = _principal_axes(centroid[triangles], owner, len(s))
        key = dot_rows(centroid[triangles], vectors[owner, :, 2])
        order[members] = triangles[np.lexsort((key, owner))]
        mid = s + (e - s) // 2
        first = count + 2 * np.arange(len(s))
        child_level[split] = first
        child.append(child_level)
        level_start = np.column_stack([s, mid]).ravel()
        level_end = np.column_stack([mid, e]).ravel()
        start.append(level_start)
        end.append(level_end)
        level = count + np.arange(len(level_start))
        count += len(level_start)
    start, end, child = np.concatenate(start), np.concatenate(end), np.concatenate(child)
    members, owner = _ranges(start, end - start)
    points = corners[order[members]].reshape(-1, 3)
    owner = np.repeat(owner, k)
    _, vectors = _principal_axes(points, owner, len(start))
    axes = np.swapaxes(vectors, 1, 2)
    local = np.einsum("pk,pjk->pj", points, axes[owner])
    group = np.concatenate([[0], np.cumsum(k * (end - start))[:-1]])
    low, high = np.minimum.reduceat(local, group, axis=0), np.maximum.reduceat(local, group, axis=0)
    centre = np.einsum("pj,pjk->pk", 0.5 * (low + high), axes)
    return order, start, end, child, centre, axes, 0.5 * (high - low)


_NEXT = np.array([1, 2, 0])


_LAST = np.array([2, 0, 1])


def _boxes_apart(centre, axes, half, a, b, tol):
    """Separating-axis test of oriented boxes ``a`` and ``b`` (index arrays): True where provably disjoint.

    The 15 axes of Gottschalk, Lin & Manocha (OBBTree, 1996) in box ``a``'s frame,
    each box padded by ``tol``.
    """
    ra, rb = axes[a], axes[b]
    ea, eb = half[a] + tol, half[b] + tol
    t = np.einsum("pij,pj->pi", ra, centre[b] - centre[a])
    c = np.matmul(ra, np.swapaxes(rb, 1, 2))
    k = np.abs(c) + 1e-15
    apart = np.any(np.abs(t) > ea + np.einsum("pij,pj->pi", k, eb), axis=1)
    apart |= np.any(np.abs(np.einsum("pi,pij->pj", t, c)) > np.einsum("pi,pij->pj", ea, k) + eb, axis=1)
    n, m = _NEXT, _LAST
    gap = np.abs(t[:, m, None] * c[:, n, :] - t[:, n, None] * c[:, m, :])
    reach = ea[:, n, None] * k[:, m, :] + ea[:, m, None] * k[:, n, :]
    reach += eb[:, None, n] * k[:, :, m] + eb[:, None, m] * k[:, :, n]
    return apart | np.any(gap > reach, axis=(1, 2))


def _close_pairs(corners, tol):
    """Pairs ``(p, 2)`` of distinct polygons ``(t, k, 3)`` whose oriented bounding boxes overlap (a dual traversal)."""
    order, start, end, child, centre, axes, half = _obb_tree(corners)
    size = end - start
    a, b, found = np.array([0]), np.array([0]), []
    while len(a):
        same = a == b
        keep = same.copy()
        keep[~same] = ~_boxes_apart(centre, axes, half, a[~same], b[~same], tol)
        a, b, same = a[keep], b[keep], same[keep]
        leaf_a, leaf_b = child[a] < 0, child[b] < 0
        done = leaf_a & leaf_b
        found.append(np.column_stack([order[start[a[done & ~same]]], order[start[b[done & ~same]]]]))
        inner_self = same & ~leaf_a
        c = child[a[inner_self]]
        split_a = ~same & ~done & ~leaf_a & (leaf_b | (size[a] >= size[b]))
        split_b = ~same & ~done & ~split_a
        ca, cb = child[a[split_a]], child[b[split_b]]
        a = np.concatenate([c, c + 1, c, ca, ca + 1, a[split_b], a[split_b]])
        b = np.concatenate([c, c + 1, c + 1, b[split_a], b[split_a], cb, cb + 1])
    return np.concatenate(found)


def self_intersections(folded, faces, eps=1e-9):
    """Number of pairs of non-adjacent folded faces that cross each other in 3D.

    Two faces sharing a vertex are adjacent and never counted. Broad phase: a tree of
    oriented bounding boxes over the faces (principal axes; thin faces get thin boxes,
    so the slivers of a finely divided strip do not all meet their neighbours as
    axis-aligned boxes or spheres around them would) walked against itself, with a
    separating-axis test of every pair of boxes. Then the faces are fan-triangulated
    and neither triangle of a pair may lie strictly on one side of the other's plane. Narrow phase: two
    triangles in general position cross iff an edge of one pierces the other, so the
    six edges are tested against the other triangle (Möller-Trumbore, strict:
    touching, a shared plane or a crossing within ``eps`` of an edge does not count).

    Parameters
    ----------
    folded : (n, 3) float
        Folded vertex positions.
    faces : (f, k) int
        Faces (quads or triangles).
    eps : float
        Relative margin of the narrow phase; the boxes are padded by ``eps`` times
        the mesh's bounding-box diagonal.

    Returns
    -------
    int
        Pairs of faces (not triangles) that cross. Two sheets that pass through each
        other exactly along coincident edges only touch face by face and are not
        counted.
    """
    points = as3d(folded)
    faces = np.asarray(faces)
    if len(faces) < 2:
        return 0
    k = faces.shape[1]
    pairs = _close_pairs(points[faces], eps * bbox_diagonal(points))
    pairs = pairs[~(faces[pairs[:, 0]][:, :, None] == faces[pairs[:, 1]][:, None, :]).any(axis=(1, 2))]
    triangles, _ = _fan_triangles(faces)
    fan = np.arange(k - 2)
    fi = np.repeat(pairs[:, 0], (k - 2) ** 2)
    fj = np.repeat(pairs[:, 1], (k - 2) ** 2)
    i = fi * (k - 2) + np.tile(np.repeat(fan, k - 2), len(pairs))
    j = fj * (k - 2) + np.tile(np.tile(fan, k - 2), len(pairs))
    ti, tj = points[triangles[i]], points[triangles[j]]
    apart = _strictly_one_side(tj, ti) | _strictly_one_side(ti, tj)
    fi, fj, ti, tj = fi[~apart], fj[~apart], ti[~apart], tj[~apart]
    hit = np.zeros(len(fi), dtype=bool)
    for edge in ((0, 1), (1, 2), (2, 0)):
        hit |= _segments_pierce(ti[:, edge[0]], ti[:, edge[1]], tj[:, 0], tj[:, 1], tj[:, 2], eps)
        hit |= _segments_pierce(tj[:, edge[0]], tj[:, edge[1]], ti[:, 0], ti[:, 1], ti[:, 2], eps)
    crossing = np.sort(np.column_stack([fi[hit], fj[hit]]), axis=1)
    return int(len(np.unique(crossing, axis=0)))
