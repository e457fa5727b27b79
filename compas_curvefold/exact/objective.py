"""The objective of the exact solve: closeness to the design curves, sliding, fairness, bounds, the target surface."""

import numpy as np
import scipy.sparse as sp

from compas_curvefold.exact.constraints import _vertex_columns
from compas_curvefold.exact.linalg import _Assembler
from compas_curvefold.geometry.curves import CurveSet
from compas_curvefold.mesh.topology import crease_hinges
from compas_curvefold.metrics.measures import dihedral_angles

_TINY = 1e-300


def _dot(a, b):
    return np.einsum("ij,ij->i", a, b)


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
