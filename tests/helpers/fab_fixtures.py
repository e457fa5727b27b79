"""FoldResults built from first principles for the output writers' tests.

``cylinder_fold`` is a genuine curved fold made by the reflection
construction: a quad strip on a general cylinder (generators along z over a
wavy cross-section) is cut by tilted planes, and the part above each cut is
mirrored in it.  Mirroring keeps lengths, so the unrolled cylinder (cumulative
chord length along the cross-section, height along the generators) is the
exact flat pattern of every quad.  Fold angles come from the folded faces by
the DESIGN.md §3 formula, so mountain and valley follow from the geometry.

``ring_pleat`` is a closed pattern (concentric rings with a hole) for the
topology of ring writers: its folded form is an axisymmetric pleat whose
planar trapezoids have true dihedral fold angles, though the rings are not
isometric to the flat ones.
"""

import numpy as np

from compas_curvefold.pipeline.fold import FoldResult


def edges_of_faces(faces):
    """Every edge once, oriented as the first face that traverses it.

    Returns
    -------
    edges : (e, 2) int
    left, right : (e,) int
        The face traversing the edge a->b, and the other one (-1 on the boundary).
    """
    seen = {}
    edges, left, right = [], [], []
    for f, face in enumerate(faces):
        for a, b in zip(face, np.roll(face, -1)):
            key = (min(a, b), max(a, b))
            if key in seen:
                right[seen[key]] = f
                continue
            seen[key] = len(edges)
            edges.append((int(a), int(b)))
            left.append(f)
            right.append(-1)
    return np.array(edges), np.array(left), np.array(right)


def fold_angles(points, faces, edges, left, right):
    """Fold angle per edge, degrees, FOLD convention (DESIGN.md §3); 0 on the boundary."""
    p = points[faces]
    normals = np.cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 1])
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    interior = right >= 0
    n_left = normals[left[interior]]
    n_right = normals[right[interior]]
    d = points[edges[interior, 1]] - points[edges[interior, 0]]
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    angles = np.zeros(len(edges))
    sine = np.einsum("ij,ij->i", np.cross(n_left, n_right), d)
    cosine = np.einsum("ij,ij->i", n_left, n_right)
    angles[interior] = -np.degrees(np.arctan2(sine, cosine))
    return angles


def _reflection(normal, offset):
    """4x4 affine reflection in the plane n.x = offset (n normalised here)."""
    n = np.asarray(normal, dtype=float)
    n = n / np.linalg.norm(n)
    matrix = np.eye(4)
    matrix[:3, :3] -= 2.0 * np.outer(n, n)
    matrix[:3, 3] = 2.0 * offset / np.linalg.norm(normal) * n
    return matrix


def _apply(matrix, points):
    return points @ matrix[:3, :3].T + matrix[:3, 3]


def _grid_result(folded, flat, rows, columns, closed, design_curves, units):
    """Assemble a FoldResult on a rows x columns vertex grid (row = curve, column = ruling)."""
    count = columns if closed else columns - 1
    faces = []
    for i in range(rows - 1):
        for k in range(count):
            k1 = (k + 1) % columns
            faces.append([i * columns + k, i * columns + k1, (i + 1) * columns + k1, (i + 1) * columns + k])
    faces = np.array(faces)
    if closed:
        faces = faces[:, [0, 3, 2, 1]]
    edges, left, right = edges_of_faces(faces)
    row = edges // columns
    col = edges % columns
    along_curve = row[:, 0] == row[:, 1]
    on_sheet_edge = along_curve & np.isin(row[:, 0], [0, rows - 1])
    end_ruling = ~along_curve & (not closed) & np.isin(col[:, 0], [0, columns - 1])
    kind = np.where(on_sheet_edge | end_ruling, "boundary", np.where(along_curve, "crease", "ruling"))
    angles = fold_angles(folded, faces, edges, left, right)
    angles[kind == "boundary"] = 0.0
    assignment = np.where(kind == "boundary", "B", np.where(angles < 0, "M", "V"))
    edge_curve = np.where(along_curve, row[:, 0], -1)
    return FoldResult(
        folded=folded,
        flat=flat,
        faces=faces,
        edges=edges,
        edge_kind=kind,
        fold_angle=angles,
        assignment=assignment,
        edge_curve=edge_curve,
        design_curves=design_curves,
        closed=closed,
        units=units,
    )


def cylinder_fold(divisions=24, length=1.5, height=1.0, amplitude=0.08, tilts=(0.9, 0.6, 1.1), units="Meters"):
    """A strip on the cylinder over y = a sin(2 pi x), folded along len(tilts) reflection creases.

    Crease j lies in the plane z + tilt_j * y = h_j (h_j evenly spaced in the
    height); the part above it is mirrored in that plane, after the mirrors of
    the creases below.  Curve 0 (z = 0) and the top (z = height) bound the sheet.

    Returns
    -------
    FoldResult
        ``(len(tilts) + 2) * (divisions + 1)`` vertices, model units ``units``.
    """
    tilts = np.asarray(tilts, dtype=float)
    levels = np.linspace(0.0, height, len(tilts) + 2)

    def section(s):
        return np.stack([s, amplitude * np.sin(2 * np.pi * s), np.zeros_like(s)], axis=1)

    def heights(s):
        c = section(s)
        creases = [levels[j + 1] - tilts[j] * c[:, 1] for j in range(len(tilts))]
        return np.stack([np.zeros(len(s))] + creases + [np.full(len(s), height)])

    mirrors = [np.eye(4)]
    for j, tilt in enumerate(tilts):
        mirrors.append(mirrors[-1] @ _reflection([0.0, tilt, 1.0], levels[j + 1]))

    def fold(s):
        c = section(s)
        t = heights(s)
        rows = [_apply(mirrors[min(i, len(tilts))], c + t[i][:, None] * [0.0, 0.0, 1.0]) for i in range(len(t))]
        return np.stack(rows)

    s = np.linspace(0.0, length, divisions + 1)
    chords = np.linalg.norm(np.diff(section(s), axis=0), axis=1)
    u = np.concatenate([[0.0], np.cumsum(chords)])
    t = heights(s)
    flat = np.stack([np.broadcast_to(u, t.shape), t], axis=-1).reshape(-1, 2)
    folded = fold(s).reshape(-1, 3)
    dense = fold(np.linspace(0.0, length, 8 * divisions + 1))
    result = _grid_result(folded, flat, len(t), divisions + 1, False, list(dense), units)
    result.report = _report(result, "exact")
    return result


def ring_pleat(divisions=32, radii=(0.3, 0.45, 0.6, 0.75, 0.9), rise=0.06, units="Meters"):
    """Concentric rings around a hole, pleated alternately up and down.

    Returns
    -------
    FoldResult
        Closed (``closed=True``), ``len(radii) * divisions`` vertices.
    """
    radii = np.asarray(radii, dtype=float)
    theta = np.linspace(0.0, 2 * np.pi, divisions, endpoint=False)
    ring = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    flat = (radii[:, None, None] * ring[None]).reshape(-1, 2)
    z = rise * (np.arange(len(radii)) % 2)
    shrink = 0.97 * radii
    folded = np.concatenate(
        [(shrink[:, None, None] * ring[None]).reshape(-1, 2), np.repeat(z, divisions)[:, None]], axis=1
    )
    dense_theta = np.linspace(0.0, 2 * np.pi, 4 * divisions, endpoint=False)
    design = [
        np.stack([r * np.cos(dense_theta), r * np.sin(dense_theta), np.full_like(dense_theta, h)], axis=1)
        for r, h in zip(shrink, z)
    ]
    result = _grid_result(folded, flat, len(radii), divisions, True, design, units)
    result.report = _report(result, "kangaroo")
    return result


def with_mixed_crease(result, curve):
    """A copy whose crease ``curve`` turns from its assignment to the other one halfway along.

    The fold angles of the second half change sign with it, so angle and
    assignment agree; the folded geometry is left as it is (a case for the
    writers' run splitting, as a relaxed result with a near-flat stretch has).
    """
    members = np.flatnonzero((result.edge_curve == curve) & (result.edge_kind == "crease"))
    order = np.argsort(result.flat[result.edges[members]].mean(axis=1)[:, 0])
    flipped = members[order[len(order) // 2 :]]
    angles = result.fold_angle.copy()
    angles[flipped] *= -1.0
    assignment = result.assignment.copy()
    assignment[flipped] = np.where(angles[flipped] < 0, "M", "V")
    return FoldResult(**{**result.__dict__, "fold_angle": angles, "assignment": assignment})


def _report(result, mode):
    """Harness-style figures measured on the fixture itself."""
    lengths_flat = np.linalg.norm(np.diff(result.flat[result.edges], axis=1)[:, 0], axis=1)
    lengths_folded = np.linalg.norm(np.diff(result.folded[result.edges], axis=1)[:, 0], axis=1)
    drift = float(np.max(np.abs(lengths_flat - lengths_folded) / lengths_folded))
    return {
        "mode": mode,
        "vertices": int(len(result.folded)),
        "faces": int(len(result.faces)),
        "edge_length_drift_max": drift,
        "converged": True,
        "iterations": 12,
        "settings": {"mode": mode, "closed": bool(result.closed)},
    }
