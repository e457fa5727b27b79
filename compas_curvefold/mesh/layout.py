"""The face-by-face flat layout of a polygon mesh (a strip unroller), with no relaxation.

Laying out the faces of a folded mesh whose faces are planar and whose
interior vertices are flat gives its isometric flat pattern; on a mesh that
is not quite developable the faces off the spanning tree absorb the angle
defect.  Kangaroo mode starts its unfolding from this layout; exact mode's
flat pattern is this layout.
"""

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import breadth_first_order
from scipy.sparse.linalg import splu

from compas_curvefold.mesh.topology import edges_from_faces
from compas_curvefold.mesh.topology import face_areas_signed
from compas_curvefold.mesh.topology import face_normals


def planar_frames(points, faces):
    """Every face in 2D coordinates of its own best-fit plane, (f, k, 2), orientation kept.

    The plane's normal is oriented along the face's Newell normal, so a face
    running counter-clockwise about its normal runs counter-clockwise in 2D.
    """
    x = points[faces]
    centred = x - x.mean(axis=1, keepdims=True)
    _, _, vt = np.linalg.svd(centred)
    normal = face_normals(points, faces)
    e1 = vt[:, 0]
    e2 = np.cross(normal, e1)
    return np.stack([np.einsum("fkj,fj->fk", centred, e1), np.einsum("fkj,fj->fk", centred, e2)], axis=-1)


def lay_out_faces(points, faces, start=0):
    """Lay a polygon mesh out in the plane, face by face (a strip unroller).

    Face ``start`` is placed in its own best-fit plane; every face reached
    across an edge ``u v`` whose ends are placed places its corners not yet
    placed as apexes of triangles on that edge: at the foot and height the
    corner has over ``u v`` in 3D, on the side the face's orientation gives.
    Every edge and diagonal from ``u`` or ``v`` so keeps its folded length to
    round-off; the placement runs in extended precision (``np.longdouble``
    where the platform has it), so the round-off of the edge directions does
    not pile up from face to face.  Each vertex is placed once, by the first
    face that reaches it in breadth-first order: faces along the spanning
    tree keep their folded shape; the others absorb the folded mesh's angle
    defect, which a central start spreads evenly.  The faces at one
    breadth-first depth are placed together.

    Parameters
    ----------
    points : (n, 3) float
        Folded positions, model units.
    faces : (f, k) int
        Consistently oriented faces.
    start : int

    Returns
    -------
    (n, 2) float
        Faces counter-clockwise when the folded faces run counter-clockwise
        about their normals.
    """
    points = np.asarray(points, dtype=float)
    faces = np.asarray(faces)
    normals = face_normals(points, faces).astype(np.longdouble)
    exact = points.astype(np.longdouble)
    order, parent, u, v = _spanning_tree(faces, start)
    depth = np.zeros(len(faces), dtype=int)
    for face in order[1:].tolist():
        depth[face] = depth[parent[face]] + 1
    rank = np.empty(len(faces), dtype=int)
    rank[order] = np.arange(len(order))
    corner_face = np.repeat(np.arange(len(faces)), faces.shape[1])
    corner_vertex = faces.ravel()
    first = np.full(len(points), len(faces))
    np.minimum.at(first, corner_vertex, rank[corner_face])
    placing = (first[corner_vertex] == rank[corner_face]) & (corner_face != start)
    placing &= first[corner_vertex] < len(faces)
    face_of, vertex_of = corner_face[placing], corner_vertex[placing]
    by_depth = np.argsort(depth[face_of], kind="stable")
    face_of, vertex_of = face_of[by_depth], vertex_of[by_depth]
    bounds = np.searchsorted(depth[face_of], np.arange(depth.max() + 2))
    flat = np.full((len(points), 2), np.nan, dtype=np.longdouble)
    flat[faces[start]] = planar_frames(points, faces[start : start + 1])[0]
    for lo, hi in zip(bounds[:-1], bounds[1:]):
        if hi > lo:
            g, w = face_of[lo:hi], vertex_of[lo:hi]
            flat[w] = _apexes(exact, flat, u[g], v[g], w, normals[g])
    return flat.astype(float)


def _spanning_tree(faces, start):
    """Breadth-first order of the faces from ``start``, each face's parent and the edge u -> v it is reached over.

    Returns
    -------
    order : (r,) int
        The faces reachable from ``start``, breadth first.
    parent : (f,) int
        The face each was reached from (-9999 for ``start`` and faces not reached).
    u, v : (f,) int
        The shared edge, oriented as it runs in the parent face.
    """
    edges, edge_faces = edges_from_faces(faces)
    inner = edge_faces[:, 1] >= 0
    left, right = edge_faces[inner].T
    a, b = edges[inner].T
    f = len(faces)
    graph = sp.csr_matrix((np.ones(2 * len(left)), (np.r_[left, right], np.r_[right, left])), shape=(f, f))
    order, parent = breadth_first_order(graph, start, directed=False, return_predecessors=True)
    u, v = np.zeros(f, dtype=int), np.zeros(f, dtype=int)
    from_left = parent[right] == left
    from_right = parent[left] == right
    u[right[from_left]], v[right[from_left]] = a[from_left], b[from_left]
    u[left[from_right]], v[left[from_right]] = b[from_right], a[from_right]
    return order, parent, u, v


def _apexes(points, flat, u, v, corners, normal):
    """Flat positions (m, 2) of vertices ``corners`` (m,), each the apex of a triangle over its placed edge u -> v.

    A corner ``w`` lies at ``foot`` along and ``height`` off its edge, as in 3D
    (``foot = (w - u) . e / |e|``, ``height = |(w - u) x e| / |e|``,
    ``e = v - u``), to the left of ``u -> v`` when the triangle ``u v w``
    runs counter-clockwise about its face's ``normal`` (m, 3).
    """
    e = points[v] - points[u]
    length = np.sqrt(np.einsum("ij,ij->i", e, e))
    w = points[corners] - points[u]
    foot = np.einsum("ij,ij->i", w, e) / length
    cross = np.cross(e, w)
    height = np.sqrt(np.einsum("ij,ij->i", cross, cross)) / length
    height = np.where(np.einsum("ij,ij->i", cross, normal) < 0, -height, height)
    along = flat[v] - flat[u]
    along /= np.sqrt(np.einsum("ij,ij->i", along, along))[:, None]
    left = np.stack([-along[:, 1], along[:, 0]], axis=1)
    return flat[u] + foot[:, None] * along + height[:, None] * left


def central_face(mesh):
    """Index of a quad in the middle strip and column."""
    strips = mesh.n_curves - 1
    columns = len(mesh.faces) // strips
    return (strips // 2) * columns + columns // 2


def _majority_sense(flat, faces):
    """+1 when most faces of a flat pattern run counter-clockwise (ties included), else -1."""
    areas = face_areas_signed(flat, faces)
    return -1.0 if np.count_nonzero(areas < 0) > np.count_nonzero(areas > 0) else 1.0


def counter_clockwise(flat, faces):
    """The flat pattern mirrored in x when most of its faces run clockwise."""
    if _majority_sense(flat, faces) < 0:
        return flat * np.array([-1.0, 1.0])
    return flat


def layout_face(mesh, x):
    """The face the flat layout starts from: :func:`~compas_curvefold.mesh.layout.central_face`, turned on rings.

    On a ring the layout's two fronts meet half way round, where the seam's
    edges take up the round-off of the folded mesh's holonomy; an absolute
    error there is a relative drift inversely proportional to the edges'
    length, so the start turns round the middle strip until the rulings
    at the seam are as long as possible.
    """
    face = central_face(mesh)
    if not mesh.closed:
        return face
    rows = mesh.rows
    columns = rows.shape[1]
    shortest = np.linalg.norm(x[rows[1:]] - x[rows[:-1]], axis=2).min(axis=0)
    seam = (np.arange(columns)[:, None] + columns // 2 + np.arange(-1, 3)[None, :]) % columns
    turn = int(np.argmax(shortest[seam].min(axis=1)))
    return face - face % columns + turn


def refine_layout(points, faces, flat, iterations=10):
    """A flat layout brought to the folded lengths of every edge and face diagonal by Gauss-Newton steps.

    The face-by-face layout places every vertex once, so the folded mesh's
    round-off (its last 1e-14 of angle defect) piles up along the spanning
    tree onto the faces off it.  Least squares on all the lengths at once,
    over the edges and diagonals of every face, spreads it instead, in two
    rounds of up to ``iterations`` steps each, every step kept when it
    lowers the round's sum of squares (what the steps minimise; a first step
    can raise the largest residual while it lowers the rest, as on a million
    vertices), the round going on while the steps halve the sum or lower the
    largest residual, each round passing on its layout with the fewest faces
    turned against the others (a mesh that is not developable has only a
    least-squares layout, which can turn faces over) and then the least
    largest residual:

    * on the lengths, ``sum (|q_b - q_a| - l_ab)^2``: it brings a mesh's
      face-by-face layout to round-off of the lengths in one or two steps up
      to half a million vertices; at a million (6 x 166,666 divisions, drift
      2e-2 face by face) its steps converge only linearly (about fourfold in
      the largest residual a step, the first raising it) and the round takes
      all its steps, to a drift near 1e-5;
    * on the relative lengths, ``sum ((|q_b - q_a| - l_ab) / l_ab)^2``: the
      strips' quads are long and thin (rulings a seventh of the sheet long,
      edges along the creases a divisions-th), and the first round gives
      every length the same absolute share of the folded mesh's round-off,
      a relative drift of 5e-9 on the short edges of 6 x 20480 divisions;
      this round lets the long lengths take it, down to 7e-12, the float64
      resolution of the short edges' flat coordinates (their spacing over
      the edge's length).  Its normal equations are worse conditioned by
      the square of the lengths' ratio: at a million vertices its steps help
      little or not at all.

    The first layout vertex stays put (two coordinates) and so does the
    coordinate across the longest edge from it (the rotation), so the steps
    are well defined.

    Parameters
    ----------
    points : (n, 3) float
        Folded positions, model units.
    faces : (f, k) int
    flat : (n, 2) float
        The layout to refine (:func:`lay_out_faces`), model units.
    iterations : int
        Gauss-Newton steps of each round (each one sparse factorisation).

    Returns
    -------
    (n, 2) float
        The refined layout; the input where no step lowers the residuals.
    """
    points, faces = np.asarray(points, dtype=float), np.asarray(faces)
    flat = np.asarray(flat, dtype=float)[:, :2].copy()
    k = faces.shape[1]
    pairs = np.concatenate([np.stack([faces[:, i], faces[:, j]], axis=1) for i in range(k) for j in range(i + 1, k)])
    pairs = np.unique(np.sort(pairs, axis=1), axis=0)
    a, b = pairs[:, 0], pairs[:, 1]
    rest = np.linalg.norm(points[b] - points[a], axis=1)
    anchor = int(faces[0, 0])
    touching = np.flatnonzero((a == anchor) | (b == anchor))
    other = np.where(a[touching] == anchor, b[touching], a[touching])
    along = flat[other] - flat[anchor]
    turn = int(other[np.argmax(np.abs(along[:, 0]) + np.abs(along[:, 1]))])
    fixed_axis = 1 if abs(flat[turn, 0] - flat[anchor, 0]) >= abs(flat[turn, 1] - flat[anchor, 1]) else 0
    keep = np.ones(2 * len(flat), dtype=bool)
    keep[[2 * anchor, 2 * anchor + 1, 2 * turn + fixed_axis]] = False
    columns = np.cumsum(keep) - 1
    rows = np.repeat(np.arange(len(pairs)), 4)
    cols = np.stack([2 * a, 2 * a + 1, 2 * b, 2 * b + 1], axis=1).ravel()
    use = keep[cols]

    sense = _majority_sense(flat, faces)

    def turned(q):
        """Faces of layout q turned against most faces of the input."""
        return np.count_nonzero(sense * face_areas_signed(q, faces) <= 0.0)

    for scale in (np.ones_like(rest), rest):

        def residuals(q, scale=scale):
            return (np.linalg.norm(q[b] - q[a], axis=1) - rest) / scale

        r = residuals(flat)
        best, best_key = flat, (turned(flat), np.abs(r).max())
        for _ in range(int(iterations)):
            d = flat[b] - flat[a]
            u = d / (np.linalg.norm(d, axis=1) * scale)[:, None]
            vals = np.concatenate([-u, u], axis=1).ravel()
            J = sp.csc_matrix((vals[use], (rows[use], columns[cols[use]])), shape=(len(pairs), int(keep.sum())))
            step = splu((J.T @ J).tocsc()).solve(-(J.T @ r))
            trial = flat.ravel().copy()
            trial[keep] += step
            trial = trial.reshape(-1, 2)
            r_trial = residuals(trial)
            if not r_trial @ r_trial < r @ r:
                break
            key = (turned(trial), np.abs(r_trial).max())
            going_on = r_trial @ r_trial <= 0.5 * (r @ r) or key[1] < np.abs(r).max()
            flat, r = trial, r_trial
            if key < best_key:
                best, best_key = flat, key
            if not going_on:
                break
        flat = best
    return flat


def isometric_layout(points, faces, start=0):
    """The flat pattern of a developable mesh: :func:`lay_out_faces`, :func:`refine_layout`, faces counter-clockwise."""
    return counter_clockwise(refine_layout(points, faces, lay_out_faces(points, faces, start)), faces)
