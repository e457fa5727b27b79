"""Exact mode: a truly developable folded strip mesh and its isometric flat pattern.

The folded mesh solves a constrained nonlinear least-squares problem in the
vertex positions ``x`` (all coordinates centred and divided by the design
diagonal):

* **equality constraints** ``c(x) = 0``: every quad planar (the tetrahedron
  volume of its corners over a fixed size of the quad: the signed distance
  between its diagonals, relative; the size is fixed again where the final
  projection starts, so that there this row bounds ``metrics.face_planarity``
  from above), the corner angles around every interior vertex summing to
  2 pi, and for closed (ring) creases the holonomy of the annulus: the
  outer boundary, developed through its corner angles, turns by exactly
  2 pi and closes (two translation equations);
* **objective** ``1/2 |r(x)|^2``: every crease vertex's and every crease
  edge midpoint's distance to the tangent line of its design curve at its
  foot point (re-linearised every iteration, so vertices slide along their
  curves, and an edge cannot cut across a bend; the ends of open curves keep
  their point), a weak pull back along the curve (sliding stays where it helps),
  a small fairness term (second differences of the displacement along every
  curve), a one-sided bound keeping every interior crease folded by at least
  ``fold_min`` in the sense (mountain or valley) of the pleated start (a
  crease that stops folding is a singular point of the constraints, where
  the projections slow down from quadratic to linear), a one-sided bound
  keeping every crease edge at least ``spacing_min`` of its untouched
  length (vertices sliding together collapse quads into triangles, another
  singular point) and optionally the normal distance of the face centres
  to the target surface.

The solve runs on a hierarchy of strip meshes on the same curves, from
``ExactSettings.coarsest`` divisions up to the mesh asked for, each level
doubling the divisions (:func:`division_levels`): the coarsest level runs
phases 1 and 2 from two starts, every finer level starts from the level below
interpolated along the creases (:func:`prolong`; a developable mesh stays
developable where the divisions double) and runs them from there, and phase 3
runs on the finest.  The crease shape is settled on the coarse levels, where
a step costs little; the fine levels add detail, so a 100k-vertex mesh costs
a few factorisations of its own size.  The phases, each stopped by a
tolerance:

1. **Projection onto the constraints** from the start, and again from a
   pleated copy of it (interior creases moved alternately off the sheet by
   ``pleat`` degrees of strip tilt, which picks a mountain/valley pattern):
   Levenberg-Marquardt on ``c`` with minimum-norm steps
   ``dx = -A^T (A A^T + lambda I)^-1 c`` (solved as the augmented system
   ``[[I, A^T], [A, -lambda I]]``, which keeps them accurate where
   constraints are nearly dependent).  Phase 2 runs from both; the
   better one goes on to phase 3.
2. **SQP** with Gauss-Newton Hessians: each step solves the sparse KKT
   system ``[[J^T J + mu I, A^T], [A, -delta I]]`` (analytic ``A = dc/dx`` and
   ``J = dr/dx`` assembled without loops over faces; one sparse LU), is
   brought back onto the constraints by second-order corrections (the same
   LU, right-hand side ``[0, -c]``) or, where they stall, projection steps,
   and accepted when the objective falls, every quad stays convex (rulings
   do not cross) and the constraints hold to ``optimise_tol``; ``mu``
   follows the ratio of actual to predicted decrease.  It stops when the
   objective's relative decrease or the step falls below its tolerance (on
   a refined level also after a few rejected steps in a row).
3. **Final projection**: the quads' scales fixed afresh, Gauss-Newton on
   ``c`` alone with minimum-norm steps (damped only when a step does not
   lower the residual), until planarity
   and angle defects (measured as :mod:`compas_curvefold.metrics` does) and
   the holonomy meet their tolerances and the residual stops falling (or
   falls only slowly, where constraints are nearly dependent).

With planar quads, flat vertices and (on rings) trivial holonomy the folded
mesh is intrinsically flat, so laying it out face by face
(:func:`compas_curvefold.unfold.lay_out_faces`, from :func:`layout_face`)
gives its isometric flat pattern without any relaxation.

A design whose creases lie on a doubly curved surface cannot be folded
exactly with its creases in place (Gauss-Bonnet): the constraints move the
creases off their curves as little as the (local) optimum allows, and
:attr:`ExactResult.crease_report` says which creases move most.  How far
they must move depends on the creases' shape: at a folded crease the two
strips' tangent planes are mirror images in the crease's osculating plane,
so its normal curvature and its curvature within the sheet satisfy
``tan(fold / 2) = |k_n| / k_g``; a crease whose curvature in the sheet
vanishes (the inflections of a wave) must straighten out of a target that
bends it.
"""

import time
from dataclasses import asdict
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from compas_curvefold.curves import CreaseCurve
from compas_curvefold.curves import CurveSet
from compas_curvefold.errors import InputError
from compas_curvefold.mesh import strip_mesh
from compas_curvefold.metrics import EDGE_SAMPLES
from compas_curvefold.metrics import angle_defects
from compas_curvefold.metrics import boundary_vertices
from compas_curvefold.metrics import edge_samples
from compas_curvefold.metrics import face_planarity
from compas_curvefold.unfold import central_face
from compas_curvefold.unfold import counter_clockwise
from compas_curvefold.unfold import lay_out_faces

_TINY = 1e-300
# Smallest damping of the final projection's A A^T: its steps are Gauss-Newton to round-off.
_POLISH_DAMPING = 1e-18
# The final projection goes on while its residual falls, down to this.
_ROUND_OFF = 1e-15
# Accepted projection steps that must halve the residual between them, or the projection gives up.
_STALL = 10
# Rejected SQP steps in a row after which a level refined from a coarser one stops (it starts near its optimum).
_PATIENCE = 3
# Smallest regularisation factorised by a projection step; smaller ones are reached by iterative refinement.
_STABLE_DAMPING = 1e-10
_REFINEMENTS = 3
# Second-order corrections of an SQP step (with its own factorisation) before projection steps take over.
_CORRECTIONS = 4


@dataclass
class ExactSettings:
    """Tolerances, weights and limits of the exact solve.

    Attributes
    ----------
    planarity_tol : float
        Largest face planarity accepted (relative, as ``metrics.face_planarity``).
    angle_tol : float
        Largest angle defect accepted at an interior vertex, radians; also
        the tolerance of the ring holonomy (turning in radians, closure
        relative to the design diagonal).
    optimise_tol : float
        Largest scaled constraint residual of the iterates of the SQP phase.
    objective_tol : float
        The SQP phase stops when an accepted step lowers the objective by
        less than this fraction.
    step_tol : float
        ... or moves no vertex farther than this fraction of the design diagonal.
    crease : float
        Weight of the vertices' distance to their design curves.
    slide : float
        Weight of the vertices' displacement along their curves.
    fairness : float
        Weight of the second differences of the displacement along the curves.
    surface : float
        Weight of the face centres' distance to the target surface (0: off).
    fold : float
        Weight of the fold-angle bound: a crease folding by less than
        ``fold_min`` in its sense (mountain or valley, taken from the pleated
        start) is pushed to fold further (0: off).
    fold_min : float
        Smallest fold angle of a crease, degrees.  Keeping every crease
        folded keeps the constraints regular (a crease that stops folding
        is a singular point of planarity and angle sums together).
    spacing : float
        Weight of the spacing bound: an edge along a crease shorter than
        ``spacing_min`` of its length in the untouched mesh is pushed to
        lengthen (0: off).  Vertices bunching up where they slide collapse
        quads into triangles, whose planarity is degenerate.
    spacing_min : float
        Smallest length of a crease edge, as a fraction of its untouched length.
    pleat : float
        Tilt of the strips, degrees, of a second, pleated start (0: only the
        start as given); the solve keeps whichever start ends closer to the design.
    convexity : float
        Smallest sine of a corner angle accepted in a quad (keeps rulings
        from crossing and quads from folding over).
    damping : float
        Initial Levenberg-Marquardt ``mu`` of the SQP phase.
    regularisation : float
        ``delta`` of the KKT system's constraint block (raised a thousandfold
        whenever a factorisation is singular).  Too small a value lets
        dependent constraints (a crease that stops folding) blow the
        multipliers up and round-off spoil the step.
    max_iterations : int
        Safety limit on the steps of each phase; reaching it in the final
        projection means the solve did not converge.
    coarsest : int
        Divisions of the coarsest level of the solve (see :func:`division_levels`);
        at least the mesh's divisions: one level.
    """

    planarity_tol: float = 1e-10
    angle_tol: float = 1e-10
    optimise_tol: float = 1e-6
    objective_tol: float = 1e-3
    step_tol: float = 1e-9
    crease: float = 1.0
    slide: float = 0.1
    fairness: float = 1e-2
    surface: float = 0.0
    fold: float = 1.0
    fold_min: float = 3.0
    spacing: float = 1.0
    spacing_min: float = 0.25
    pleat: float = 12.0
    convexity: float = 0.05
    damping: float = 1.0
    regularisation: float = 1e-12
    max_iterations: int = 300
    coarsest: int = 16

    def check(self):
        """Raise InputError on settings no solve can use."""
        positive = ("planarity_tol", "angle_tol", "optimise_tol", "objective_tol", "step_tol", "crease", "damping")
        for name in positive:
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise InputError(f"{name} is {value}; give a finite value > 0")
        for name in ("slide", "fairness", "surface", "fold", "spacing", "regularisation"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0):
                raise InputError(f"{name} is {value}; give a finite value >= 0")
        if not 0.0 <= self.fold_min < 90.0:
            raise InputError(f"fold_min is {self.fold_min} degrees; give an angle from 0 to 90 degrees")
        if not 0.0 <= self.spacing_min < 1.0:
            raise InputError(f"spacing_min is {self.spacing_min}; give a fraction from 0 to 1")
        if not 0.0 <= self.pleat < 60.0:
            raise InputError(f"pleat is {self.pleat} degrees; give a strip tilt from 0 to 60 degrees")
        if not 0.0 <= self.convexity < 1.0:
            raise InputError(f"convexity is {self.convexity}; give a sine from 0 to 1")
        if int(self.coarsest) < 3:
            raise InputError(f"coarsest is {self.coarsest} divisions; give at least 3")
        if int(self.max_iterations) < 1:
            raise InputError(f"max_iterations is {self.max_iterations}; give at least 1")

    def as_dict(self):
        """JSON-ready settings."""
        return asdict(self)


@dataclass
class ExactResult:
    """The developable folded mesh, its flat pattern and how the solve went.

    Attributes
    ----------
    mesh : StripMesh
        Same topology as the input, developable vertex positions (model units).
    flat : (n, 2) float
        The flat pattern laid out face by face, faces counter-clockwise.
    history : dict of str -> list of float
        Per accepted step: ``start`` (0 the start as given, 1 the pleated
        start), ``iteration``, ``phase`` (0 projection, 1 SQP, 2 final
        projection; the final projection follows the better start), ``constraint_max`` (largest scaled constraint),
        ``planarity_max``, ``angle_defect_max``, ``holonomy_max``,
        ``objective``, ``step`` (largest vertex move / diagonal), ``damping``
        and ``seconds`` since the start.
    iterations : int
        Accepted steps of all phases.
    converged : bool
        Every tolerance was met.
    seconds : float
    crease_report : list of dict
        Per design curve (mesh order): ``curve`` (index), ``name``,
        ``deviation_max`` and ``deviation_rms`` (distance of its vertices to
        the design curve / design diagonal), worst first.
    """

    mesh: object
    flat: np.ndarray
    history: dict
    iterations: int
    converged: bool
    seconds: float
    crease_report: list


# --------------------------------------------------------------------------- geometry kernels


def _corners(faces):
    """Corner index arrays (4f,): the corner's vertex, the next and the previous vertex of its face."""
    return faces.ravel(), np.roll(faces, -1, axis=1).ravel(), np.roll(faces, 1, axis=1).ravel()


def _cross(a, b):
    """Row-wise cross products of (m, 3) arrays."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


def _dot(a, b):
    return np.einsum("ij,ij->i", a, b)


def corner_angles(x, vertex, nxt, prv):
    """Corner angles (m,) and their gradients with respect to the corner, next and previous vertex, (m, 3) each.

    The angle between ``a = x[nxt] - x[vertex]`` and ``b = x[prv] - x[vertex]``
    is ``atan2(|a x b|, a . b)`` (as ``metrics.corner_angle_sums``); its
    gradient is ``(a x n) / (|a|^2 |n|)`` in ``a`` and ``(n x b) / (|b|^2 |n|)``
    in ``b`` with ``n = a x b``.
    """
    a, b = x[nxt] - x[vertex], x[prv] - x[vertex]
    n = _cross(a, b)
    sine = np.sqrt(_dot(n, n))
    angle = np.arctan2(sine, _dot(a, b))
    safe = np.maximum(sine, _TINY)
    grad_a = _cross(a, n) / (_dot(a, a) * safe)[:, None]
    grad_b = _cross(n, b) / (_dot(b, b) * safe)[:, None]
    return angle, -(grad_a + grad_b), grad_a, grad_b


def quad_volumes(x, faces):
    """Tetrahedron volumes (x6) of the quads' corners (f,) and their gradients (f, 4, 3)."""
    p = x[faces]
    e1, e2, e3 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0], p[:, 3] - p[:, 0]
    g1, g2, g3 = _cross(e2, e3), _cross(e3, e1), _cross(e1, e2)
    volume = _dot(e1, g1)
    return volume, np.stack([-(g1 + g2 + g3), g1, g2, g3], axis=1)


def corner_sines(x, faces):
    """Sine of every corner angle of the quads (f, 4), signed by the normal of the quad's diagonals.

    Negative at a reflex corner and at every corner of a quad that has turned
    over; a convex quad, whose rulings do not cross, has all four positive.
    """
    p = x[faces]
    normal = _cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 1])
    normal /= np.maximum(np.linalg.norm(normal, axis=1), _TINY)[:, None]
    a, b = np.roll(p, -1, axis=1) - p, np.roll(p, 1, axis=1) - p
    lengths = np.linalg.norm(a, axis=2) * np.linalg.norm(b, axis=2)
    return np.einsum("fkj,fj->fk", np.cross(a, b), normal) / np.maximum(lengths, _TINY)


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
    n1, n2 = _cross(e, x[c] - x[a]), _cross(x[d] - x[a], e)
    length2 = _dot(e, e)
    length = np.sqrt(length2)
    angle = np.arctan2(_dot(_cross(n1, n2), e) / np.maximum(length, _TINY), _dot(n1, n2))
    grad_c = -(length / np.maximum(_dot(n1, n1), _TINY))[:, None] * n1
    grad_d = -(length / np.maximum(_dot(n2, n2), _TINY))[:, None] * n2
    foot_c = _dot(x[c] - x[a], e) / np.maximum(length2, _TINY)
    foot_d = _dot(x[d] - x[a], e) / np.maximum(length2, _TINY)
    grad_b = -(foot_c[:, None] * grad_c + foot_d[:, None] * grad_d)
    grad_a = -(grad_c + grad_d + grad_b)
    return angle, (grad_a, grad_b, grad_c, grad_d)


def _hinge_edges(mesh):
    """Indices of the interior crease edges (between two faces)."""
    return np.flatnonzero((np.asarray(mesh.edge_kind) == "crease") & (np.asarray(mesh.edge_faces)[:, 1] >= 0))


def crease_hinges(mesh):
    """The interior crease edges as hinges (4, h) int: edge ends a, b and the wing vertices c, d.

    ``c`` follows ``b`` in the face on which the edge runs a -> b, ``d``
    follows ``a`` in the other face.
    """
    faces = np.asarray(mesh.faces)
    inner = _hinge_edges(mesh)
    a, b = np.asarray(mesh.edges)[inner].T.copy()
    left, right = np.asarray(mesh.edge_faces)[inner].T.copy()
    forward = np.any((faces[left] == a[:, None]) & (np.roll(faces[left], -1, axis=1) == b[:, None]), axis=1)
    left[~forward], right[~forward] = right[~forward], left[~forward]

    def after(face, vertex):
        position = np.argmax(faces[face] == vertex[:, None], axis=1)
        return faces[face, (position + 1) % faces.shape[1]]

    return np.stack([a, b, after(left, b), after(right, a)])


class _Assembler:
    """Sparse matrices whose pattern stays the same from call to call, assembled from (rows, cols, vals).

    The pattern of every key is sorted and its duplicates found once; later
    calls only sum the values into place (``np.bincount``), which costs far
    less than a COO to CSR conversion per call.
    """

    def __init__(self):
        self._patterns = {}

    def __call__(self, key, rows, cols, vals, shape):
        """The csr matrix ``shape`` with ``vals`` summed at (rows, cols)."""
        pattern = self._patterns.get(key)
        if pattern is None or pattern[0] != len(vals):
            linear = np.asarray(rows, dtype=np.int64) * shape[1] + np.asarray(cols, dtype=np.int64)
            unique, inverse = np.unique(linear, return_inverse=True)
            row_of, col_of = np.divmod(unique, shape[1])
            indptr = np.searchsorted(row_of, np.arange(shape[0] + 1))
            pattern = (len(vals), inverse.ravel(), col_of, indptr)
            self._patterns[key] = pattern
        _, inverse, indices, indptr = pattern
        data = np.bincount(inverse, weights=vals, minlength=len(indices))
        return sp.csr_matrix((data, indices, indptr), shape=shape)


def _vertex_columns(vertices):
    """Columns (m, 3) of the coordinates of vertices (m,)."""
    return 3 * np.asarray(vertices)[:, None] + np.arange(3)


# --------------------------------------------------------------------------- constraints


class Constraints:
    """The equality constraints of exact developability on a strip mesh, with their analytic Jacobian.

    Rows: one per quad (planarity), one per interior vertex (angle sum),
    and on rings three more (the outer boundary's turning and closure).

    Parameters
    ----------
    mesh : StripMesh
    x0 : (n, 3) float
        Scaled start positions: they fix every quad's scale (see :meth:`rescale`).
    """

    def __init__(self, mesh, x0):
        self.faces = np.asarray(mesh.faces)
        self.n = len(x0)
        self.vertex, self.nxt, self.prv = _corners(self.faces)
        interior = ~boundary_vertices(self.faces, self.n)
        self.interior = np.flatnonzero(interior)
        self.row_of_vertex = np.full(self.n, -1)
        self.row_of_vertex[self.interior] = len(self.faces) + np.arange(len(self.interior))
        self.interior_corner = np.flatnonzero(interior[self.vertex])
        self.rescale(x0)
        self.ring = mesh.rows[0] if mesh.closed else None
        self.m = len(self.faces) + len(self.interior) + (3 if mesh.closed else 0)
        self._assemble = _Assembler()

    def rescale(self, x):
        """Fix every quad's scale ``|d1 x d2| (|d1| + |d2|) / 2`` (diagonals ``d1``, ``d2``) at positions x.

        The planarity rows are the tetrahedron volumes (x6) over these
        scales: at x itself, the signed distance between the quad's
        diagonals over its mean diagonal, of which
        ``metrics.face_planarity`` is between a half and the whole on convex
        quads.  Away from x a quad that shrinks or thins shrinks its row
        with it; rescaling before the final projection keeps the row and
        the metric in step.
        """
        p = x[self.faces]
        d1, d2 = p[:, 2] - p[:, 0], p[:, 3] - p[:, 1]
        self.face_scale = (
            np.linalg.norm(_cross(d1, d2), axis=1) * 0.5 * (np.linalg.norm(d1, axis=1) + np.linalg.norm(d2, axis=1))
        )

    def __call__(self, x, jacobian=True):
        """Scaled residuals (m,) and, when asked, their Jacobian (m, 3n) csr."""
        volume, grad_volume = quad_volumes(x, self.faces)
        angle, *grads = corner_angles(x, self.vertex, self.nxt, self.prv)
        sums = np.bincount(self.vertex, weights=angle, minlength=self.n)
        parts = [volume / self.face_scale, sums[self.interior] - 2.0 * np.pi]
        if self.ring is not None:
            parts.append(self._holonomy(x, angle))
        c = np.concatenate(parts)
        if not jacobian:
            return c
        rows, cols, vals = [], [], []
        f = len(self.faces)
        rows.append(np.repeat(np.arange(f), 12))
        cols.append(_vertex_columns(self.faces.ravel()).ravel())
        vals.append((grad_volume / self.face_scale[:, None, None]).ravel())
        k = self.interior_corner
        for who, grad in zip((self.vertex, self.nxt, self.prv), grads):
            rows.append(np.repeat(self.row_of_vertex[self.vertex[k]], 3))
            cols.append(_vertex_columns(who[k]).ravel())
            vals.append(grad[k].ravel())
        if self.ring is not None:
            for r, cc, v in self._holonomy_jacobian(x, angle, grads):
                rows.append(r)
                cols.append(cc)
                vals.append(v)
        A = self._assemble("A", np.concatenate(rows), np.concatenate(cols), np.concatenate(vals), (self.m, 3 * self.n))
        return c, A

    # -- holonomy of an annulus: develop the outer boundary through its corner angles

    def _ring_corners(self):
        """Corner indices (N, 2) at the outer ring's vertices (k), in ring order."""
        ring = self.ring
        at_ring = np.flatnonzero(np.isin(self.vertex, ring))
        position = np.searchsorted(ring, self.vertex[at_ring])
        order = np.argsort(position, kind="stable")
        return at_ring[order].reshape(len(ring), -1)

    def _boundary_walk(self, x, angle):
        """Turning angles (N,), edge vectors (N, 3), lengths (N,) and headings (N,) of the developed outer ring."""
        ring = self.ring
        corners = self._ring_corners()
        theta = angle[corners].sum(axis=1)
        turn = np.pi - theta
        edge = x[np.roll(ring, -1)] - x[ring]
        length = np.linalg.norm(edge, axis=1)
        heading = np.concatenate([[0.0], np.cumsum(turn[1:])])
        return turn, edge, length, heading, corners

    def _holonomy(self, x, angle):
        turn, _, length, heading, _ = self._boundary_walk(x, angle)
        closure_x = np.sum(length * np.cos(heading))
        closure_y = np.sum(length * np.sin(heading))
        return np.array([turn.sum() - 2.0 * np.pi, closure_x, closure_y])

    def _holonomy_jacobian(self, x, angle, grads):
        """(rows, cols, vals) blocks of the three holonomy rows.

        d(turning) = -sum of d(theta_j) over the ring; d(closure) = sum_k u_k dL_k
        - sum_{j >= 1} W_j d(theta_j) with W_j = sum_{k >= j} L_k u_perp_k.
        """
        _, edge, length, heading, corners = self._boundary_walk(x, angle)
        ring, first = self.ring, self.m - 3
        perp = np.column_stack([-np.sin(heading), np.cos(heading)]) * length[:, None]
        tail = np.cumsum(perp[::-1], axis=0)[::-1]
        tail[0] = 0.0
        per_corner = np.repeat(-tail, corners.shape[1], axis=0)
        flat_corners = corners.ravel()
        weights = {first: -np.ones(len(flat_corners)), first + 1: per_corner[:, 0], first + 2: per_corner[:, 1]}
        blocks = []
        for row, weight in weights.items():
            for who, grad in zip((self.vertex, self.nxt, self.prv), grads):
                columns = _vertex_columns(who[flat_corners]).ravel()
                blocks.append((np.full(len(columns), row), columns, (grad[flat_corners] * weight[:, None]).ravel()))
        unit = edge / np.maximum(length, _TINY)[:, None]
        along = np.column_stack([np.cos(heading), np.sin(heading)])
        for j in (0, 1):
            g = (unit * along[:, j : j + 1]).ravel()
            row = np.full(len(g), first + 1 + j)
            blocks.append((row, _vertex_columns(np.roll(ring, -1)).ravel(), g))
            blocks.append((row, _vertex_columns(ring).ravel(), -g))
        return blocks


# --------------------------------------------------------------------------- objective


def _normal_projectors(tangents):
    """Projectors (m, 3, 3) onto the planes normal to unit tangents (m, 3) (zero tangents: the identity)."""
    return np.eye(3)[None] - tangents[:, :, None] * tangents[:, None, :]


def _second_differences(mesh):
    """(p, n) csr: second differences along every curve (cyclic on rings), interior points of open curves."""
    rows = mesh.rows
    if mesh.closed:
        centre = rows
        before, after = np.roll(rows, 1, axis=1), np.roll(rows, -1, axis=1)
    else:
        centre, before, after = rows[:, 1:-1], rows[:, :-2], rows[:, 2:]
    centre, before, after = centre.ravel(), before.ravel(), after.ravel()
    p = np.arange(len(centre))
    data = np.concatenate([np.ones(len(p)), -2.0 * np.ones(len(p)), np.ones(len(p))])
    return sp.csr_matrix(
        (data, (np.tile(p, 3), np.concatenate([before, centre, after]))), shape=(len(p), len(mesh.vertices))
    )


class Objective:
    """Closeness to the design curves, sliding, fairness, the fold-angle bound and (optional) the target surface.

    Parameters
    ----------
    mesh : StripMesh
    curves : list of CreaseCurve
        Scaled design curves in mesh order.
    rest : (n, 3) float
        Scaled untouched positions (fairness keeps the displacement from them smooth).
    settings : ExactSettings
    surface : target surface, optional
    transform : callable, optional
        Scaled (m, 3) positions -> model positions, for the surface.
    fold_signs : (h,) float, optional
        The sense (+1 or -1, as :func:`dihedral_angles`) in which every hinge
        of :func:`crease_hinges` folds; without it there is no fold-angle bound.
    """

    def __init__(self, mesh, curves, rest, settings, surface=None, transform=None, fold_signs=None):
        self.curves = CurveSet(curves)
        self.curve_of = mesh.vertex_curve
        self.n = len(rest)
        self.pinned = np.zeros(self.n, dtype=bool)
        self.pinned[mesh.end_vertices()] = True
        self.rest = rest
        self.weight = settings.crease
        self._hints = {}
        self._assemble = _Assembler()
        tangent = self._feet(rest, self.curve_of, "vertices")[1] * settings.slide
        self.slide = sp.csr_matrix(
            (tangent.ravel(), (np.repeat(np.arange(self.n), 3), np.arange(3 * self.n))), shape=(self.n, 3 * self.n)
        )
        self.slide_rest = self.slide @ rest.ravel()
        laplace = _second_differences(mesh)
        self.fair = sp.kron(laplace, sp.identity(3), format="csr") * settings.fairness
        self.fair_rest = self.fair @ rest.ravel()
        self.faces = np.asarray(mesh.faces)
        self.surface = surface if settings.surface > 0 else None
        self.surface_weight = settings.surface
        self.transform = transform
        self.hinges = crease_hinges(mesh) if fold_signs is not None and settings.fold > 0 else None
        self.fold_signs = None if self.hinges is None else np.asarray(fold_signs, dtype=float)
        self.fold_weight = settings.fold
        self.fold_min = np.radians(settings.fold_min)
        self.spacing_weight = settings.spacing
        self.spacing_min = settings.spacing_min
        self.spaced, _ = mesh.curve_edges()
        self.spaced_rest = np.linalg.norm(rest[self.spaced[:, 1]] - rest[self.spaced[:, 0]], axis=1)

    def __call__(self, x, jacobian=True):
        """Residuals (p,) and, when asked, their Jacobian (p, 3n) csr, re-linearised at ``x``."""
        foot, t = self._feet(x, self.curve_of, "vertices")
        t[self.pinned] = 0.0
        foot[self.pinned] = self.rest[self.pinned]
        projector = _normal_projectors(t)
        d = x - foot
        r_curve = self.weight * np.einsum("nij,nj->ni", projector, d).ravel()
        r_chord, chord_projector = self._chord_residuals(x)
        r_slide = self.slide @ x.ravel() - self.slide_rest
        r_fair = self.fair @ x.ravel() - self.fair_rest
        parts = [r_curve, r_chord, r_slide, r_fair]
        if self.surface is not None:
            normal, offset = self._surface_planes(x)
            centre = x[self.faces].mean(axis=1)
            parts.append(self.surface_weight * (_dot(normal, centre) - offset))
        if self.hinges is not None:
            angle, grads = dihedral_angles(x, *self.hinges)
            shortfall = np.minimum(self.fold_signs * angle - self.fold_min, 0.0)
            parts.append(self.fold_weight * shortfall)
        if self.spacing_weight > 0:
            edge = x[self.spaced[:, 1]] - x[self.spaced[:, 0]]
            length = np.sqrt(_dot(edge, edge))
            short = np.minimum(length / self.spaced_rest - self.spacing_min, 0.0)
            parts.append(self.spacing_weight * short)
        r = np.concatenate(parts)
        if not jacobian:
            return r
        blocks = [self._curve_jacobian(projector), self._chord_jacobian(chord_projector), self.slide, self.fair]
        if self.surface is not None:
            blocks.append(self._surface_jacobian(normal))
        if self.hinges is not None:
            blocks.append(self._fold_jacobian(grads, shortfall < 0))
        if self.spacing_weight > 0:
            blocks.append(self._spacing_jacobian(edge, length, short < 0))
        return r, sp.vstack(blocks, format="csr")

    def _fold_jacobian(self, grads, active):
        """(h, 3n) csr of the fold-angle bound: the hinges' angle gradients where the bound is active."""
        h = self.hinges.shape[1]
        scale = self.fold_weight * self.fold_signs * active
        cols = np.concatenate([_vertex_columns(who) for who in self.hinges], axis=1)
        vals = np.concatenate([grad * scale[:, None] for grad in grads], axis=1)
        rows = np.repeat(np.arange(h), cols.shape[1])
        return self._assemble("fold", rows, cols.ravel(), vals.ravel(), (h, 3 * self.n))

    def _spacing_jacobian(self, edge, length, active):
        """(e_c, 3n) csr of the spacing bound: the crease edges' relative length gradients where it is active."""
        e = len(self.spaced)
        scale = self.spacing_weight * active / (self.spaced_rest * np.maximum(length, _TINY))
        grad = edge * scale[:, None]
        cols = np.concatenate([_vertex_columns(self.spaced[:, 0]), _vertex_columns(self.spaced[:, 1])], axis=1)
        vals = np.concatenate([-grad, grad], axis=1)
        rows = np.repeat(np.arange(e), 6)
        return self._assemble("spacing", rows, cols.ravel(), vals.ravel(), (e, 3 * self.n))

    def _feet(self, points, curve_of, key):
        """Foot points (m, 3) of points on their curves and the curves' unit tangents there (m, 3).

        The search starts at the segments found by the previous call with
        the same ``key`` (the positions move little from call to call).
        """
        foot, _, segment = self.curves.track(points, curve_of, self._hints.get(key))
        self._hints[key] = segment
        return foot, self.curves.tangents(segment)

    def _chord_residuals(self, x):
        """Distances (3 e_c,) of the crease edges' midpoints to their curves' tangent lines, and the projectors.

        Without them a long edge could cut straight across a bend of its
        curve while its two ends stay on it.
        """
        midpoint = 0.5 * (x[self.spaced[:, 0]] + x[self.spaced[:, 1]])
        curve = self.curve_of[self.spaced[:, 0]]
        foot, t = self._feet(midpoint, curve, "chords")
        projector = _normal_projectors(t)
        return self.weight * np.einsum("nij,nj->ni", projector, midpoint - foot).ravel(), projector

    def _chord_jacobian(self, projector):
        """(3 e_c, 3n) csr of :meth:`_chord_residuals`: half the projector on either end of every edge."""
        e = len(self.spaced)
        rows = np.tile(np.repeat(np.arange(3 * e), 3), 2)
        cols = np.concatenate([np.repeat(_vertex_columns(end), 3, axis=0).ravel() for end in self.spaced.T])
        vals = np.tile(0.5 * self.weight * projector.ravel(), 2)
        return self._assemble("chords", rows, cols, vals, (3 * e, 3 * self.n))

    def _curve_jacobian(self, projector):
        rows = np.repeat(np.arange(3 * self.n), 3)
        cols = np.repeat(_vertex_columns(np.arange(self.n)), 3, axis=0).ravel()
        return self._assemble("vertices", rows, cols, self.weight * projector.ravel(), (3 * self.n, 3 * self.n))

    def _surface_planes(self, x):
        """Unit normals (f, 3) and offsets (f,) of the surface's tangent planes at the face centres' foot points."""
        centre = self.transform(x[self.faces].mean(axis=1))
        uv = self.surface.closest_uv(centre)
        foot = self.surface.points(uv)
        normal = self.surface.normals(uv)
        scaled_foot = self.transform(foot, inverse=True)
        return normal, _dot(normal, scaled_foot)

    def _surface_jacobian(self, normal):
        f = len(self.faces)
        rows = np.repeat(np.arange(f), 12)
        cols = _vertex_columns(self.faces.ravel()).ravel()
        vals = np.repeat(self.surface_weight * 0.25 * normal[:, None, :], 4, axis=1).ravel()
        return self._assemble("surface", rows, cols, vals, (f, 3 * self.n))


# --------------------------------------------------------------------------- solve


class _Scale:
    """Model positions <-> scaled positions (centred, divided by the design diagonal)."""

    def __init__(self, points):
        self.centre = 0.5 * (points.max(axis=0) + points.min(axis=0))
        self.diagonal = float(np.linalg.norm(points.max(axis=0) - points.min(axis=0)))

    def __call__(self, x, inverse=False):
        if inverse:
            return (np.asarray(x) - self.centre) / self.diagonal
        return self.centre + self.diagonal * np.asarray(x)


def _factor(matrix):
    """Sparse LU of a structurally symmetric matrix (minimum degree on A^T + A, diagonal pivots)."""
    return splu(matrix, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options={"SymmetricMode": True})


def saddle_matrix(H, A, delta):
    """The csc matrix ``[[H, A^T], [A, -delta I]]`` of (n, n) ``H`` and (m, n) ``A``, assembled in one pass."""
    H, A = H.tocoo(), A.tocoo()
    n, m = H.shape[0], A.shape[0]
    diagonal = np.arange(n, n + m)
    rows = np.concatenate([H.row, A.col, A.row + n, diagonal])
    cols = np.concatenate([H.col, A.row + n, A.col, diagonal])
    vals = np.concatenate([H.data, A.data, A.data, np.full(m, -delta)])
    return sp.csc_matrix((vals, (rows, cols)), shape=(n + m, n + m))


def factor_saddle(H, A, delta, target=None):
    """LU of :func:`saddle_matrix`, raising ``delta`` a thousandfold while the factorisation is singular.

    Parameters
    ----------
    H, A : sparse matrices
    delta : float
        Regularisation of the factorised matrix.
    target : float, optional
        Solve for the matrix with this (smaller) regularisation instead,
        by iterative refinement on the factorisation with ``delta``: the
        diagonal-pivot LU of a quasi-definite matrix is stable only while
        its regularisation is not too small.

    Returns
    -------
    callable
        ``solve(top, bottom)``: the (n,) upper part of the solution for the
        right-hand side ``[top, bottom]``.
    """
    n = H.shape[0]
    delta = max(delta, 1e-300)
    while True:
        try:
            lu = _factor(saddle_matrix(H, A, delta))
            break
        except RuntimeError:
            if delta > 1e-3:
                raise
            delta *= 1e3
    if target is None or target >= delta:
        return lambda top, bottom: lu.solve(np.concatenate([top, bottom]))[:n]
    exact = saddle_matrix(H, A, target).tocsr()

    def solve(top, bottom):
        rhs = np.concatenate([top, bottom])
        z = lu.solve(rhs)
        for _ in range(_REFINEMENTS):
            z += lu.solve(rhs - exact @ z)
        return z[:n]

    return solve


def kkt_step(J, r, A, c, mu, delta):
    """The SQP step of min |r + J dx|^2 / 2 + mu |dx|^2 / 2 subject to A dx = -c.

    Returns
    -------
    dx : (3n,) float
    predicted : float
        The model's change of the objective, ``g . dx + dx . J^T J dx / 2``.
    correct : callable
        ``correct(c_new)``: the step (3n,) of least ``dx . (J^T J + mu I) dx``
        with ``A dx = -c_new``, from the same factorisation (a second-order
        correction back onto the constraints).
    """
    n = J.shape[1]
    gradient = J.T @ r
    H = (J.T @ J + mu * sp.identity(n)).tocoo()
    solve = factor_saddle(H, A, delta)
    dx = solve(-gradient, -c)
    Jdx = J @ dx
    zeros = np.zeros(n)
    return dx, float(gradient @ dx + 0.5 * Jdx @ Jdx), lambda c_new: solve(zeros, -c_new)


def projection_step(A, c, damping, refine=False):
    """The minimum-norm Gauss-Newton step ``-A^T (A A^T + damping I)^-1 c`` onto the linearised constraints, (3n,).

    Solved as the augmented system ``[[I, A^T], [A, -damping I]]`` rather than
    through ``A A^T``, whose condition number is the square of ``A``'s: near
    dependent constraints keep the step accurate to round-off.  With
    ``refine`` the system is factorised with a damping of at least
    ``_STABLE_DAMPING`` and solved for ``damping`` by iterative refinement.
    """
    n = A.shape[1]
    if not refine:
        return factor_saddle(sp.identity(n), A, damping)(np.zeros(n), -c)
    return factor_saddle(sp.identity(n), A, max(damping, _STABLE_DAMPING), target=damping)(np.zeros(n), -c)


def pleated_start(mesh, x, tilt):
    """Interior creases moved alternately along the mesh normals so every strip tilts by ``tilt`` degrees.

    Parameters
    ----------
    mesh : StripMesh
    x : (n, 3) float
        Positions.
    tilt : float
        Degrees; crease i moves by (-1)^i * (w / 2) * tan(tilt), w its mean
        distance to the neighbouring creases.

    Returns
    -------
    (n, 3) float
    """
    rows = mesh.rows
    normals = _vertex_normals(x, mesh.faces)
    gap = np.linalg.norm(x[rows[1:]] - x[rows[:-1]], axis=2)
    offset = np.zeros(rows.shape)
    sign = (-1.0) ** np.arange(1, len(rows) - 1)[:, None]
    offset[1:-1] = sign * 0.25 * (gap[1:] + gap[:-1]) * np.tan(np.radians(tilt))
    return x + offset.ravel()[:, None] * normals


def _vertex_normals(x, faces):
    """Unit vertex normals (n, 3): sums of the quads' diagonal cross products."""
    p = x[faces]
    normal = _cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 1])
    total = np.zeros_like(x)
    for corner in range(faces.shape[1]):
        np.add.at(total, faces[:, corner], normal)
    return total / np.maximum(np.linalg.norm(total, axis=1), _TINY)[:, None]


class _Solver:
    """The three phases of :func:`develop_exact` on scaled positions, with their history."""

    KEYS = (
        "divisions",
        "start",
        "iteration",
        "phase",
        "constraint_max",
        "planarity_max",
        "angle_defect_max",
        "holonomy_max",
        "objective",
        "step",
        "damping",
        "seconds",
    )

    def __init__(self, settings, clock):
        self.settings = settings
        self.clock = clock
        self.iterations = 0
        self.start = 0
        self.history = {key: [] for key in self.KEYS}

    def use(self, problem):
        """Solve the given level from now on."""
        self.faces = np.asarray(problem.mesh.faces)
        self.constraints = problem.constraints
        self.objective = problem.objective
        self.divisions = problem.divisions

    def figures(self, x, c):
        """Planarity max, angle-defect max (metrics definitions) and holonomy residual max."""
        planarity = float(face_planarity(x, self.faces).max())
        defects = angle_defects(x, self.faces)
        defect = float(np.nanmax(defects)) if np.any(~np.isnan(defects)) else 0.0
        holonomy = float(np.abs(c[-3:]).max()) if self.constraints.ring is not None else 0.0
        return planarity, defect, holonomy

    def feasible(self, figures):
        planarity, defect, holonomy = figures
        return planarity <= self.settings.planarity_tol and max(defect, holonomy) <= self.settings.angle_tol

    def record(self, phase, x, c, f, step, mu):
        """Append one history row; returns the feasibility figures."""
        figures = self.figures(x, c)
        row = (self.divisions, self.start, self.iterations, phase, np.abs(c).max(initial=0.0), *figures, f, step, mu)
        for key, value in zip(self.KEYS, row + (time.perf_counter() - self.clock,)):
            self.history[key].append(float(value))
        return figures

    def value(self, x):
        r = self.objective(x, jacobian=False)
        return 0.5 * float(r @ r)

    def convex(self, x):
        return bool(corner_sines(x, self.faces).min() > self.settings.convexity)

    def project(self, x, tol, limit, phase=None):
        """Levenberg-Marquardt on the constraints until max |c| <= tol (or ``limit`` tries).

        It also stops when ``_STALL`` accepted steps in a row have not
        halved the residual: such a start is stuck far from the constraints.
        Returns the positions and their largest scaled residual; records
        every accepted step when ``phase`` is given.
        """
        c, A = self.constraints(x)
        damping = 1e-12
        tries = 0
        norms = [np.linalg.norm(c)]
        while np.abs(c).max(initial=0.0) > tol and tries < limit:
            if len(norms) > _STALL and norms[-1] > 0.5 * norms[-1 - _STALL]:
                break
            tries += 1
            dx = projection_step(A, c, damping).reshape(-1, 3)
            trial = x + dx
            c_trial = self.constraints(trial, jacobian=False)
            if not np.linalg.norm(c_trial) < np.linalg.norm(c):
                damping *= 10.0
                continue
            x, damping = trial, max(damping / 10.0, 1e-15)
            c, A = self.constraints(x)
            norms.append(np.linalg.norm(c))
            if phase is not None:
                self.iterations += 1
                self.record(phase, x, c, self.value(x), float(np.linalg.norm(dx, axis=1).max()), damping)
        return x, float(np.abs(c).max(initial=0.0))

    def corrected(self, x, correct, bound):
        """x brought back onto the constraints: second-order corrections, then projection steps if need be.

        Returns the positions and their largest scaled residual (infinite,
        without projection steps, when the corrections stall at an objective
        of ``bound`` or more: the step would be rejected anyway).
        """
        tol = self.settings.optimise_tol
        c = self.constraints(x, jacobian=False)
        for _ in range(_CORRECTIONS):
            if np.abs(c).max(initial=0.0) <= tol:
                return x, float(np.abs(c).max(initial=0.0))
            trial = x + correct(c).reshape(-1, 3)
            c_trial = self.constraints(trial, jacobian=False)
            if not np.linalg.norm(c_trial) < 0.5 * np.linalg.norm(c):
                break
            x, c = trial, c_trial
        if self.value(x) >= bound:
            return x, np.inf
        return self.project(x, tol, 8)

    def optimise(self, x, mu, patience):
        """SQP steps from a point that meets the constraints to ``optimise_tol``.

        Starts with damping ``mu`` and gives up after ``patience`` rejected
        steps in a row (or when ``mu`` passes 1e10); returns the positions
        and the last damping.
        """
        s = self.settings
        r, J = self.objective(x)
        c, A = self.constraints(x)
        f = 0.5 * float(r @ r)
        rejected = 0
        for _ in range(int(s.max_iterations)):
            dx, predicted, correct = kkt_step(J, r, A, c, mu, s.regularisation)
            trial, residual = self.corrected(x + dx.reshape(-1, 3), correct, f)
            f_trial = self.value(trial) if residual <= s.optimise_tol else np.inf
            if not (f_trial < f and self.convex(trial)):
                mu *= 4.0
                rejected += 1
                if mu > 1e10 or rejected >= patience:
                    return x, mu
                continue
            rejected = 0
            ratio = (f_trial - f) / predicted if predicted < 0 else 0.0
            mu = mu / 5.0 if ratio > 0.75 else (mu * 2.0 if ratio < 0.25 else mu)
            decrease = (f - f_trial) / max(f, _TINY)
            step = float(np.linalg.norm(dx.reshape(-1, 3), axis=1).max())
            x = trial
            r, J = self.objective(x)
            c, A = self.constraints(x)
            f = 0.5 * float(r @ r)
            self.iterations += 1
            self.record(1, x, c, f, step, mu)
            if decrease <= s.objective_tol or step <= s.step_tol:
                return x, mu
        return x, mu

    def polish(self, x):
        """Gauss-Newton on the constraints alone until the tolerances hold and the residual stops falling.

        Going on to round-off once the tolerances hold costs a step or two
        (the convergence is quadratic) and keeps the face-by-face layout's
        edge-length drift at round-off too; where the constraints are
        nearly dependent (a crease whose fold angle passes through zero) the
        convergence is linear, and once the tolerances hold the projection
        stops after ``_STALL`` steps in a row that do not halve the residual.  A step that does not lower the
        residual is retried once by iterative refinement on a factorisation
        with a stable damping (large meshes, whose factorisation at the
        smallest damping loses its accuracy), then with a hundredfold
        damping (Levenberg-Marquardt).
        """
        s = self.settings
        self.constraints.rescale(x)
        c, A = self.constraints(x)
        figures = self.figures(x, c)
        damping = _POLISH_DAMPING
        refine = False
        slow = 0
        for _ in range(int(s.max_iterations)):
            dx = projection_step(A, c, damping, refine).reshape(-1, 3)
            trial = x + dx
            c_trial, A_trial = self.constraints(trial)
            falling = bool(np.linalg.norm(c_trial) < np.linalg.norm(c))
            slow = slow + 1 if np.linalg.norm(c_trial) > 0.5 * np.linalg.norm(c) else 0
            if self.feasible(figures) and (np.abs(c).max() <= _ROUND_OFF or not falling or slow > _STALL):
                break
            if not falling and not refine and damping < _STABLE_DAMPING:
                refine = True
                continue
            if not falling:
                damping = max(100.0 * damping, 1e-12)
                if damping > 1.0:
                    break
                continue
            damping = max(damping / 100.0, _POLISH_DAMPING)
            x, c, A = trial, c_trial, A_trial
            self.iterations += 1
            figures = self.record(2, x, c, self.value(x), float(np.linalg.norm(dx, axis=1).max()), damping)
        return x, self.feasible(figures)

    def best_of(self, starts, mu, patience=np.inf):
        """Projection and SQP (see :meth:`optimise`) from every start.

        Returns the scaled positions that end closest to the design and the
        damping their SQP ended with.
        """
        s = self.settings
        best, best_value, best_start, best_mu = None, (np.inf, np.inf), 0, mu
        for index, x in enumerate(starts):
            self.start = index
            c = self.constraints(x, jacobian=False)
            self.record(0, x, c, self.value(x), 0.0, 0.0)
            x, residual = self.project(x, s.optimise_tol, int(s.max_iterations), phase=0)
            ended = mu
            if residual <= s.optimise_tol:
                x, ended = self.optimise(x, mu, patience)
            value = self.value(x) if residual <= s.optimise_tol and self.convex(x) else np.inf
            key = (value, residual)
            if best is None or key < best_value:
                best, best_value, best_start, best_mu = x, key, index, ended
        self.start = best_start
        return best, best_mu


def division_levels(divisions, coarsest):
    """Divisions of the levels of the solve, coarsest first.

    ``divisions`` is halved (rounded up) while the half stays at or above
    ``coarsest``: 32 with 16 gives [16, 32], 24 with 16 gives [24] and 100 with
    16 gives [25, 50, 100].
    """
    levels = [int(divisions)]
    while (levels[-1] + 1) // 2 >= max(int(coarsest), 3):
        levels.append((levels[-1] + 1) // 2)
    return levels[::-1]


def prolong(x, coarse, fine):
    """Positions of a coarse strip mesh carried to a finer one on the same curves, (n_fine, 3).

    Fine vertex k of a curve sits at the same fraction of the curve's
    divisions as on the coarse mesh, interpolated linearly along the coarse
    crease polyline.  Where the fine divisions are a multiple of the coarse
    ones every fine quad lies in a coarse quad and every fine vertex keeps
    the coarse angle sums, so a developable coarse mesh stays developable.
    """
    fractions = np.arange(fine.n_per_curve) * coarse.divisions / fine.divisions
    left = np.minimum(np.floor(fractions).astype(int), coarse.divisions)
    weight = (fractions - left)[None, :, None]
    right = (left + 1) % coarse.n_per_curve if coarse.closed else np.minimum(left + 1, coarse.n_per_curve - 1)
    rows = x[coarse.rows]
    return ((1.0 - weight) * rows[:, left % coarse.n_per_curve] + weight * rows[:, right]).reshape(-1, 3)


@dataclass
class _Problem:
    """One level of the solve: its strip mesh, scaled untouched positions, constraints and objective."""

    mesh: object
    rest: np.ndarray
    constraints: object
    objective: object

    @property
    def divisions(self):
        return self.mesh.divisions


def _problem(mesh, curves, scale, x, settings, surface, signs_from):
    """The level of ``mesh`` (untouched, model units): quad scales fixed at x, fold senses at signs_from (scaled)."""
    rest = scale(mesh.vertices, inverse=True)
    signs = fold_senses(mesh, signs_from)
    return _Problem(mesh, rest, Constraints(mesh, x), Objective(mesh, curves, rest, settings, surface, scale, signs))


def develop_exact(mesh, curves, surface=None, settings=None, start=None, progress=None):
    """Make a strip mesh exactly developable while keeping its creases near their design curves.

    Without ``start`` the solve runs on a hierarchy of strip meshes on the
    same curves (:func:`division_levels` down to ``settings.coarsest``): the
    coarsest level is solved from the untouched mesh and its pleated copy,
    every finer level starts from the level below (:func:`prolong`) and
    goes on from there, and the final projection runs on the finest.

    Parameters
    ----------
    mesh : StripMesh
        The untouched strip mesh (``mesh.strip_mesh``).
    curves : list of CreaseCurve
        The ordered design curves the mesh was built on.
    surface : target surface, optional
        Needed when ``settings.surface > 0``.
    settings : ExactSettings, optional
    start : (n, 3) float, optional
        Start positions (model units), e.g. the Kangaroo result; the solve
        then runs on ``mesh`` alone, from them and their pleated copy.
    progress : callable, optional
        ``progress(level, levels)`` after each level but the final projection.

    Returns
    -------
    ExactResult
    """
    settings = settings or ExactSettings()
    settings.check()
    if settings.surface > 0 and surface is None:
        raise InputError("the surface weight is set but no target surface was given; give a surface or weight 0")
    clock = time.perf_counter()
    scale = _Scale(np.concatenate([c.points for c in curves]))
    scaled_curves = [CreaseCurve(scale(c.points, inverse=True), closed=c.closed, name=c.name) for c in curves]
    levels = [mesh]
    if start is None:
        levels = [strip_mesh(curves, d) for d in division_levels(mesh.divisions, settings.coarsest)[:-1]] + levels
    first = levels[0]
    x = scale(first.vertices, inverse=True) if start is None else scale(_checked_start(start, mesh), inverse=True)
    starts = [x] + ([pleated_start(first, x, settings.pleat)] if settings.pleat > 0 else [])
    progress = progress or (lambda i, total: None)
    solver = _Solver(settings, clock)
    solver.use(_problem(first, scaled_curves, scale, x, settings, surface, starts[-1]))
    x, mu = solver.best_of(starts, settings.damping)
    progress(1, len(levels))
    for level, (coarse, fine) in enumerate(zip(levels[:-1], levels[1:])):
        x = prolong(x, coarse, fine)
        solver.use(_problem(fine, scaled_curves, scale, x, settings, surface, x))
        x, mu = solver.best_of([x], mu, _PATIENCE)
        progress(level + 2, len(levels))
    x, converged = solver.polish(x)
    folded = scale(x)
    flat = counter_clockwise(lay_out_faces(folded, mesh.faces, layout_face(mesh, folded)), mesh.faces)
    return ExactResult(
        mesh.with_vertices(folded),
        flat,
        solver.history,
        solver.iterations,
        bool(converged),
        time.perf_counter() - clock,
        crease_report(folded, mesh, curves, scale.diagonal),
    )


def layout_face(mesh, x):
    """The face the flat layout starts from: :func:`~compas_curvefold.unfold.central_face`, turned on rings.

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


def fold_senses(mesh, x):
    """The sense (+1 or -1) of every hinge of :func:`crease_hinges`: the sign of its crease's mean dihedral at x."""
    hinges = crease_hinges(mesh)
    angle, _ = dihedral_angles(x, *hinges)
    curve = np.asarray(mesh.edge_curve)[_hinge_edges(mesh)]
    mean = np.bincount(curve, weights=angle, minlength=mesh.n_curves)
    return np.where(mean[curve] < 0, -1.0, 1.0)


def _checked_start(start, mesh):
    start = np.asarray(start, dtype=float)
    if start.shape != mesh.vertices.shape or not np.all(np.isfinite(start)):
        raise InputError(
            f"start positions have shape {start.shape}; "
            f"give finite positions shaped like the mesh's vertices {mesh.vertices.shape}"
        )
    return start


# --------------------------------------------------------------------------- report


def crease_report(folded, mesh, curves, diagonal):
    """Per design curve: max and rms distance of its crease polyline to the curve / ``diagonal``, worst first.

    Measured, as :func:`compas_curvefold.metrics.crease_deviation`, at the
    vertices and at points spread along the edges (:func:`~compas_curvefold.metrics.edge_samples`).

    Parameters
    ----------
    folded : (n, 3) float
        Folded positions, model units.
    mesh : StripMesh
    curves : list of CreaseCurve
        Design curves in mesh order.
    diagonal : float
        Bounding-box diagonal of the design curves, model units.

    Returns
    -------
    list of dict
        ``curve``, ``name``, ``deviation_max``, ``deviation_rms``.
    """
    edges, edge_curve = mesh.curve_edges()
    points = edge_samples(folded, edges)
    curve_of = np.concatenate([mesh.vertex_curve[np.unique(edges)], np.repeat(edge_curve, EDGE_SAMPLES - 1)])
    foot, _ = CurveSet(curves).closest(points, curve_of)
    distance = np.linalg.norm(points - foot, axis=1) / diagonal
    per_max = np.zeros(len(curves))
    np.maximum.at(per_max, curve_of, distance)
    per_rms = np.sqrt(np.bincount(curve_of, weights=distance**2, minlength=len(curves)) / np.bincount(curve_of))
    order = np.argsort(-per_max, kind="stable")
    return [
        {
            "curve": int(i),
            "name": curves[i].name,
            "deviation_max": float(per_max[i]),
            "deviation_rms": float(per_rms[i]),
        }
        for i in order
    ]
