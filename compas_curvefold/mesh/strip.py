"""The strip mesh: crease curves x divisions, quads joined by line elements (rulings).

Vertex (i, k) -- point k of curve i -- has index ``i * n_per_curve + k``,
with ``n_per_curve = divisions + 1`` for open curves and ``divisions`` for
closed ones.  Quad (i, k) is ``[(i, k), (i, k+1), (i+1, k+1), (i+1, k)]``
(k + 1 taken modulo the count on rings).  Edges along curve 0 and the last
curve are the sheet's boundary, along the others creases; the edges joining
curve i to i + 1 are rulings, except the first and last column of an open
sheet, which are boundary.
"""

from dataclasses import dataclass

import numpy as np

from compas_curvefold.errors import InputError
from compas_curvefold.geometry.curves import CreaseCurve
from compas_curvefold.geometry.vectors import as3d
from compas_curvefold.mesh.topology import edges_from_faces

BOUNDARY, CREASE, RULING = "boundary", "crease", "ruling"


@dataclass
class StripMesh:
    """A quad grid between consecutive crease curves.

    Attributes
    ----------
    vertices : (n, 3) float
        Model units.
    faces : (f, 4) int
        Quads, see the module docstring for the order.
    edges : (e, 2) int
        Every edge once, oriented as traversed by its left face.
    edge_faces : (e, 2) int
        Left and right face of every edge, -1 for none (boundary).
    edge_kind : (e,) str
        ``"boundary"``, ``"crease"`` or ``"ruling"``.
    edge_curve : (e,) int
        Curve index of edges along a curve, -1 for edges across strips.
    n_curves : int
    n_per_curve : int
    closed : bool
    """

    vertices: np.ndarray
    faces: np.ndarray
    edges: np.ndarray
    edge_faces: np.ndarray
    edge_kind: np.ndarray
    edge_curve: np.ndarray
    n_curves: int
    n_per_curve: int
    closed: bool

    @property
    def rows(self):
        """(n_curves, n_per_curve) int: vertex index of (i, k)."""
        return np.arange(self.n_curves * self.n_per_curve).reshape(self.n_curves, self.n_per_curve)

    @property
    def divisions(self):
        """Segments along every curve."""
        return self.n_per_curve if self.closed else self.n_per_curve - 1

    @property
    def vertex_curve(self):
        """(n,) int: the curve each vertex lies on."""
        return np.repeat(np.arange(self.n_curves), self.n_per_curve)

    def curve_edges(self):
        """(e_c, 2) int and (e_c,) int: the edges along curves and their curve index."""
        mask = self.edge_curve >= 0
        return self.edges[mask], self.edge_curve[mask]

    def end_vertices(self):
        """(2 * n_curves,) int: first and last vertex of every open curve (empty for rings)."""
        if self.closed:
            return np.zeros(0, dtype=int)
        return self.rows[:, [0, -1]].ravel()

    def boundary_loops(self):
        """Boundary vertex loops: ``[outline]`` of an open sheet, ``[outer, hole]`` of a ring (lists of (k,) int)."""
        rows = self.rows
        if self.closed:
            return [rows[0], rows[-1]]
        return [np.concatenate([rows[0], rows[1:, -1], rows[-1, -2::-1], rows[-2:0:-1, 0]])]

    def triangles(self):
        """(2f, 3) int: each quad split along its (0, 2) diagonal, orientation kept."""
        f = self.faces
        return np.concatenate([f[:, [0, 1, 2]], f[:, [0, 2, 3]]])

    def with_vertices(self, vertices):
        """A copy with new vertex positions and the same topology."""
        return StripMesh(
            np.asarray(vertices, dtype=float).copy(),
            self.faces,
            self.edges,
            self.edge_faces,
            self.edge_kind,
            self.edge_curve,
            self.n_curves,
            self.n_per_curve,
            self.closed,
        )

    def to_compas(self):
        """A ``compas.datastructures.Mesh`` with edge attributes ``kind`` and ``curve``."""
        from compas.datastructures import Mesh

        mesh = Mesh.from_vertices_and_faces(self.vertices.tolist(), self.faces.tolist())
        mesh.update_default_edge_attributes(kind=RULING, curve=-1)
        for (a, b), kind, curve in zip(self.edges.tolist(), self.edge_kind, self.edge_curve.tolist()):
            mesh.edge_attribute((a, b), "kind", str(kind))
            mesh.edge_attribute((a, b), "curve", int(curve))
        mesh.attributes.update(n_curves=self.n_curves, n_per_curve=self.n_per_curve, closed=self.closed)
        return mesh


def strip_topology(n_curves, divisions, closed):
    """Faces, edges, kinds and curve indices of the strip grid (no coordinates).

    Returns
    -------
    faces : (f, 4) int
    edges : (e, 2) int
        Oriented as traversed by their left face.
    edge_faces : (e, 2) int
        Left and right face of every edge, -1 for none.
    edge_kind : (e,) str
    edge_curve : (e,) int
    n_per_curve : int
    """
    npc = divisions if closed else divisions + 1
    rows = np.arange(n_curves * npc).reshape(n_curves, npc)
    k = np.arange(divisions)
    kn = (k + 1) % npc
    faces = np.stack([rows[:-1][:, k], rows[:-1][:, kn], rows[1:][:, kn], rows[1:][:, k]], axis=-1).reshape(-1, 4)
    edges, edge_faces = edges_from_faces(faces)
    (ia, ka), (ib, _) = np.divmod(edges[:, 0], npc), np.divmod(edges[:, 1], npc)
    along = ia == ib
    sheet_edge = (ia == 0) | (ia == n_curves - 1)
    end_column = np.zeros(len(edges), dtype=bool) if closed else (ka == 0) | (ka == npc - 1)
    kind = np.where(along, np.where(sheet_edge, BOUNDARY, CREASE), np.where(end_column, BOUNDARY, RULING))
    curve = np.where(along, ia, -1)
    return faces, edges, edge_faces, kind.astype(str), curve, npc


def strip_mesh(curves, divisions):
    """The untouched strip mesh: every curve divided at equal arc length, equal indices joined.

    Parameters
    ----------
    curves : list of CreaseCurve
        Ordered and oriented (``curves.prepare_creases``).
    divisions : int
        Segments along every curve (>= 2).

    Returns
    -------
    StripMesh
    """
    divisions = int(divisions)
    if divisions < 2:
        raise InputError(f"divisions is {divisions}; give at least 2 segments per crease")
    closed = curves[0].closed
    if closed and divisions < 3:
        raise InputError("closed creases need at least 3 divisions; raise --divisions")
    faces, edges, edge_faces, kind, curve, npc = strip_topology(len(curves), divisions, closed)
    vertices = np.concatenate([c.divide(divisions) for c in curves])
    return StripMesh(vertices, faces, edges, edge_faces, kind, curve, len(curves), npc, closed)


def untouched_strip(design_curves, n_per_curve, closed):
    """The untouched strip mesh's vertices: every design curve divided at equal arc length.

    The same division as :func:`strip_mesh` (``CreaseCurve.divide``), from the
    design polylines alone (as a FOLD file or a Grasshopper mesh carries them).

    Parameters
    ----------
    design_curves : sequence of (k, 3) float
        Design polylines in mesh order (a closed ring may or may not repeat its
        first point).
    n_per_curve : int
        Vertices per curve.
    closed : bool
        True for closed rings: ``n_per_curve`` points with no repeated end;
        else points from start to end inclusive.

    Returns
    -------
    (len(design_curves) * n_per_curve, 3) float
        Vertex ``(i, k)`` of curve ``i`` at index ``i * n_per_curve + k``.
    """
    divisions = n_per_curve if closed else n_per_curve - 1
    return np.concatenate([CreaseCurve(as3d(curve), closed=closed).divide(divisions) for curve in design_curves])
