"""Unfold the folded strip mesh flat (paper §3.3), Kangaroo mirror.

Goals, as in the paper's Grasshopper definition (its Figure 4), on the quads
split into triangles along one diagonal:

* **OnPlane** pulls every vertex to the plane of the sheet (World XY);
* **Length** keeps every edge and quad diagonal at its folded length;
* **Hinge** drives the bend between every pair of neighbouring triangles to
  flat (a dihedral of pi, Kangaroo's rest angle 0);
* **OnCurve** pulls the boundary outward, onto the sheet's outline scaled up
  about its centre (a hole's outline is scaled down), which keeps the sheet
  stretched while it opens.

The solve starts from the folded mesh laid out flat triangle by triangle
(as Kangaroo's Unroller does for a strip), so it begins open, unfolded and
without overlaps; the Zombie solver then runs to its movement threshold,
spreading the folded mesh's remaining angle defect over the edges.  The flat pattern
is the result's (x, y): exactly planar.  The largest relative change of an
edge's length from the folded mesh to that pattern is recorded as the solve
goes; the state where it is smallest is the result, and the solve stops
once it has grown tenfold past that (on a folded mesh with nearly collapsed
quads the solve can wander off its open start and stretch edges by far more
than the layout did).  The pattern is mirrored if needed so that the faces
run counter-clockwise (the FOLD convention).
"""

import time
from dataclasses import asdict
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import breadth_first_order

from compas_curvefold import goals
from compas_curvefold.curves import CreaseCurve
from compas_curvefold.curves import CurveSet
from compas_curvefold.errors import InputError
from compas_curvefold.metrics import edge_length_drift
from compas_curvefold.metrics import edges_from_faces
from compas_curvefold.metrics import face_areas_signed
from compas_curvefold.metrics import face_normals
from compas_curvefold.solver import KangarooSolver
from compas_curvefold.solver import zombie


@dataclass
class UnfoldSettings:
    """Strengths and stopping rule of the unfolding solve.

    Attributes
    ----------
    on_plane, length, hinge, on_curve : float
        Goal strengths (Kangaroo weights; Length's weight is 2 x strength).
    outward : float
        How far the boundary target lies outside the sheet, as a fraction of
        the distance from the sheet's centre.
    threshold : float
        Zombie threshold on the mean squared velocity, relative to the
        squared bounding-box diagonal.
    max_iterations : int
    damping : float
    """

    on_plane: float = 1.0
    length: float = 10.0
    hinge: float = 1.0
    on_curve: float = 0.01
    outward: float = 0.1
    threshold: float = 1e-15
    max_iterations: int = 20000
    damping: float = 0.9

    def check(self):
        """Raise InputError on settings no solve can use."""
        for name in ("on_plane", "length", "hinge", "on_curve", "outward", "threshold"):
            value = getattr(self, name)
            if not np.isfinite(value) or value < 0:
                raise InputError(f"{name} is {value}; give a finite value >= 0")
        if int(self.max_iterations) < 10:
            raise InputError(f"max_iterations is {self.max_iterations}; give at least 10")

    def as_dict(self):
        """JSON-ready settings."""
        return asdict(self)


@dataclass
class UnfoldResult:
    """The flat pattern and how the solve went.

    Attributes
    ----------
    flat : (n, 2) float
        Flat vertex positions, model units, faces counter-clockwise.
    history : dict
    iterations : int
    converged : bool
        The Zombie threshold was reached (movement, not goal satisfaction).
    seconds : float
    """

    flat: np.ndarray
    history: dict
    iterations: int
    converged: bool
    seconds: float


def hinges(triangles):
    """(h, 4) int: (start, end, tip of left triangle, tip of right triangle) for every interior edge."""
    edges, edge_faces = edges_from_faces(triangles)
    inner = edge_faces[:, 1] >= 0
    edges, edge_faces = edges[inner], edge_faces[inner]
    tips = []
    for side in (0, 1):
        tri = triangles[edge_faces[:, side]]
        other = (tri != edges[:, :1]) & (tri != edges[:, 1:])
        tips.append(tri[other])
    return np.column_stack([edges, tips[0], tips[1]])


def boundary_loops(mesh):
    """Boundary vertex loops of a strip mesh: [outline] for open sheets, [outer, hole] for rings."""
    rows = mesh.rows
    if mesh.closed:
        return [rows[0], rows[-1]]
    return [np.concatenate([rows[0], rows[1:, -1], rows[-1, -2::-1], rows[-2:0:-1, 0]])]


def outward_targets(flat_guess, loops, outward):
    """The boundary loops scaled about the sheet's centre: outer by 1 + outward, a hole's by 1 - outward."""
    centre = flat_guess.mean(axis=0)
    curves = []
    for j, loop in enumerate(loops):
        factor = 1.0 + outward if j == 0 else 1.0 - outward
        pts = centre + factor * (flat_guess[loop] - centre)
        pts[:, 2] = 0.0
        curves.append(CreaseCurve(np.vstack([pts, pts[:1]]), closed=True, name=f"outline {j}"))
    return curves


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


def unfolding_goals(folded, start, mesh, settings):
    """OnPlane, Length, Hinge and OnCurve goals.

    Parameters
    ----------
    folded : (n, 3) float
        The folded mesh: rest lengths of every edge and quad diagonal.
    start : (n, 3) float
        Start positions on World XY: the outward boundary target is built from them.
    mesh : StripMesh
    settings : UnfoldSettings
    """
    triangles = mesh.triangles()
    lines, _ = edges_from_faces(triangles)
    rest = np.linalg.norm(folded[lines[:, 1]] - folded[lines[:, 0]], axis=1)
    n = len(folded)
    loops = boundary_loops(mesh)
    outline = CurveSet(outward_targets(start, loops, settings.outward))
    boundary = np.concatenate(loops)
    loop_of = np.concatenate([np.full(len(loop), j) for j, loop in enumerate(loops)])
    return [
        goals.OnPlane(np.arange(n), strength=settings.on_plane),
        goals.Length(lines, rest, settings.length),
        goals.Hinge(hinges(triangles), 0.0, settings.hinge),
        goals.OnCurve(boundary, outline, loop_of, settings.on_curve),
    ]


def drift_monitor(folded, edges):
    """A solver monitor recording ``drift_max``: the largest relative edge-length change of the (x, y) pattern.

    Parameters
    ----------
    folded : (n, 3) float
    edges : (e, 2) int
    """

    def monitor(x):
        return {"drift_max": float(edge_length_drift(folded, x[:, :2], edges).max())}

    return monitor


def _drift_score(figures):
    """Score of a recorded unfolding state, lower is better: its ``drift_max``."""
    return figures["drift_max"]


def central_face(mesh):
    """Index of a quad in the middle strip and column."""
    strips = mesh.n_curves - 1
    columns = len(mesh.faces) // strips
    return (strips // 2) * columns + columns // 2


def counter_clockwise(flat, faces):
    """The flat pattern mirrored in x when most of its faces run clockwise."""
    areas = face_areas_signed(flat, faces)
    if np.count_nonzero(areas < 0) > np.count_nonzero(areas > 0):
        return flat * np.array([-1.0, 1.0])
    return flat


def unfold(mesh, settings=None, progress=None):
    """Unfold a folded strip mesh into its flat pattern with Kangaroo's goals and Zombie solver.

    Parameters
    ----------
    mesh : StripMesh
        The folded mesh (``develop.develop(...).mesh``).
    settings : UnfoldSettings, optional
    progress : callable, optional

    Returns
    -------
    UnfoldResult
    """
    settings = settings or UnfoldSettings()
    settings.check()
    clock = time.perf_counter()
    folded = mesh.vertices
    start = np.zeros_like(folded)
    start[:, :2] = lay_out_faces(folded, mesh.faces, central_face(mesh))
    diagonal = float(np.linalg.norm(folded.max(axis=0) - folded.min(axis=0)))
    solver = KangarooSolver(start, unfolding_goals(folded, start, mesh, settings), damping=settings.damping)
    solved = zombie(
        solver,
        threshold=settings.threshold * diagonal**2,
        max_iterations=int(settings.max_iterations),
        monitor=drift_monitor(folded, mesh.edges),
        progress=progress,
        score=_drift_score,
    )
    flat = counter_clockwise(solved.x[:, :2].copy(), mesh.faces)
    return UnfoldResult(flat, solved.history, solved.iterations, solved.converged, time.perf_counter() - clock)
