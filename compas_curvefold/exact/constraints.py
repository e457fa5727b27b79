"""The equality constraints of exact developability and their geometric kernels, with analytic gradients.

Positions ``x`` are ``(n, 3)`` floats, centred and divided by the design
diagonal (:class:`~compas_curvefold.exact.levels.Scale`).
"""

import numpy as np

from compas_curvefold.exact.linalg import _Assembler
from compas_curvefold.geometry.vectors import cross_rows
from compas_curvefold.mesh.topology import boundary_vertices

_TINY = 1e-300


def _corners(faces):
    """Corner index arrays (4f,): the corner's vertex, the next and the previous vertex of its face."""
    return faces.ravel(), np.roll(faces, -1, axis=1).ravel(), np.roll(faces, 1, axis=1).ravel()


def _dot(a, b):
    return np.einsum("ij,ij->i", a, b)


def _corner_frames(x, vertex, nxt, prv):
    """Edge vectors ``a``, ``b`` (m, 3) of every corner, their cross product ``n``, its length and the angle (m,)."""
    a, b = x[nxt] - x[vertex], x[prv] - x[vertex]
    n = cross_rows(a, b)
    sine = np.sqrt(_dot(n, n))
    return a, b, n, sine, np.arctan2(sine, _dot(a, b))


def corner_angles(x, vertex, nxt, prv):
    """Corner angles (m,) and their gradients with respect to the corner, next and previous vertex, (m, 3) each.

    The angle between ``a = x[nxt] - x[vertex]`` and ``b = x[prv] - x[vertex]``
    is ``atan2(|a x b|, a . b)`` (as ``metrics.corner_angle_sums``); its
    gradient is ``(a x n) / (|a|^2 |n|)`` in ``a`` and ``(n x b) / (|b|^2 |n|)``
    in ``b`` with ``n = a x b``.
    """
    a, b, n, sine, angle = _corner_frames(x, vertex, nxt, prv)
    safe = np.maximum(sine, _TINY)
    grad_a = cross_rows(a, n) / np.maximum(_dot(a, a) * safe, _TINY)[:, None]
    grad_b = cross_rows(n, b) / np.maximum(_dot(b, b) * safe, _TINY)[:, None]
    return angle, -(grad_a + grad_b), grad_a, grad_b


def _quad_edges(x, faces):
    """The edges (f, 3) from every quad's first corner to the other three."""
    p = x[faces]
    return p[:, 1] - p[:, 0], p[:, 2] - p[:, 0], p[:, 3] - p[:, 0]


def quad_volumes(x, faces):
    """Tetrahedron volumes (x6) of the quads' corners (f,) and their gradients (f, 4, 3)."""
    e1, e2, e3 = _quad_edges(x, faces)
    g1, g2, g3 = cross_rows(e2, e3), cross_rows(e3, e1), cross_rows(e1, e2)
    volume = _dot(e1, g1)
    return volume, np.stack([-(g1 + g2 + g3), g1, g2, g3], axis=1)


def corner_sines(x, faces):
    """Sine of every corner angle of the quads (f, 4), signed by the normal of the quad's diagonals.

    Negative at a reflex corner and at every corner of a quad that has turned
    over; a convex quad, whose rulings do not cross, has all four positive.
    """
    p = x[faces]
    normal = cross_rows(p[:, 2] - p[:, 0], p[:, 3] - p[:, 1])
    normal /= np.maximum(np.linalg.norm(normal, axis=1), _TINY)[:, None]
    a, b = np.roll(p, -1, axis=1) - p, np.roll(p, 1, axis=1) - p
    lengths = np.linalg.norm(a, axis=2) * np.linalg.norm(b, axis=2)
    return np.einsum("fkj,fj->fk", np.cross(a, b), normal) / np.maximum(lengths, _TINY)


def _vertex_columns(vertices):
    """Columns (m, 3) of the coordinates of vertices (m,)."""
    return 3 * np.asarray(vertices)[:, None] + np.arange(3)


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
            np.linalg.norm(cross_rows(d1, d2), axis=1) * 0.5 * (np.linalg.norm(d1, axis=1) + np.linalg.norm(d2, axis=1))
        )

    def __call__(self, x, jacobian=True):
        """Scaled residuals (m,) and, when asked, their Jacobian (m, 3n) csr."""
        if jacobian:
            volume, grad_volume = quad_volumes(x, self.faces)
            angle, *grads = corner_angles(x, self.vertex, self.nxt, self.prv)
        else:  # the same values, without the gradients
            e1, e2, e3 = _quad_edges(x, self.faces)
            volume = _dot(e1, cross_rows(e2, e3))
            angle = _corner_frames(x, self.vertex, self.nxt, self.prv)[-1]
        sums = np.bincount(self.vertex, weights=angle, minlength=self.n)
        parts = [volume / self.face_scale, sums[self.interior] - 2.0 * np.pi]
        if self.ring is not None:
            parts.append(self._holonomy(x, angle))
        c = np.concatenate(parts)
        if not jacobian:
            return c
        k = self.interior_corner
        vals = [(grad_volume / self.face_scale[:, None, None]).ravel()] + [grad[k].ravel() for grad in grads]
        holonomy = self._holonomy_jacobian(x, angle, grads) if self.ring is not None else []
        vals += [v for _, _, v in holonomy]

        def index():
            f = len(self.faces)
            rows = [np.repeat(np.arange(f), 12)] + [np.repeat(self.row_of_vertex[self.vertex[k]], 3)] * 3
            cols = [_vertex_columns(self.faces.ravel()).ravel()]
            cols += [_vertex_columns(who[k]).ravel() for who in (self.vertex, self.nxt, self.prv)]
            return np.concatenate(rows + [r for r, _, _ in holonomy]), np.concatenate(
                cols + [c for _, c, _ in holonomy]
            )

        return c, self._assemble("A", index, np.concatenate(vals), (self.m, 3 * self.n))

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


class Homotopy:
    """Constraints ``c(x) - t c(x0)``: from the start ``x0`` (``t = 1``, met) to the exact constraints (``t = 0``).

    Projecting step by step while ``t`` falls keeps the path near the start:
    from a deep pleat it ends on a folded exact state, where one projection
    from the pleat lands on the flat sheet or stalls (rings).

    Parameters
    ----------
    constraints : Constraints
    x0 : (n, 3) float
        Scaled start positions.
    """

    def __init__(self, constraints, x0):
        self.constraints = constraints
        self.c0 = constraints(x0, jacobian=False)
        self.t = 1.0
        self.ring = constraints.ring

    def __call__(self, x, jacobian=True):
        """Shifted residuals (m,) and, when asked, the Jacobian of the constraints (m, 3n) csr."""
        if not jacobian:
            return self.constraints(x, jacobian=False) - self.t * self.c0
        c, A = self.constraints(x)
        return c - self.t * self.c0, A
