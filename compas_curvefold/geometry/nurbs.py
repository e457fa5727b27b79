"""NURBS curves and surfaces evaluated from their control net and knots.

Knots follow the OpenNURBS convention: a curve of degree p with n control
points stores n + p - 1 knots (no phantom end knots).  Weights are the
rational weights (1 for non-rational).  Control points are Euclidean (not
pre-multiplied by the weights).
"""

from dataclasses import dataclass
from math import comb
from typing import Callable
from typing import Optional
from typing import Tuple

import numpy as np
from scipy.interpolate import BSpline
from scipy.interpolate import make_interp_spline
from scipy.spatial import cKDTree

from compas_curvefold.errors import InputError
from compas_curvefold.geometry.vectors import bbox_diagonal

_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(16)


@dataclass
class NurbsCurveData:
    """A NURBS curve as stored in a .3dm file.

    Attributes
    ----------
    degree : int
    control_points : (n, 3) float, model units
    weights : (n,) float
    knots : (n + degree - 1,) float, OpenNURBS convention
    periodic : bool
    """

    degree: int
    control_points: np.ndarray
    weights: np.ndarray
    knots: np.ndarray
    periodic: bool = False


@dataclass
class NurbsSurfaceData:
    """A NURBS surface as stored in a .3dm file.

    Attributes
    ----------
    degree_u, degree_v : int
    control_points : (nu, nv, 3) float, model units
    weights : (nu, nv) float
    knots_u : (nu + degree_u - 1,) float, OpenNURBS convention
    knots_v : (nv + degree_v - 1,) float
    """

    degree_u: int
    degree_v: int
    control_points: np.ndarray
    weights: np.ndarray
    knots_u: np.ndarray
    knots_v: np.ndarray

    def to_data(self):
        """The surface as JSON-ready lists (the inverse of :meth:`from_data`)."""
        return {
            "degree_u": int(self.degree_u),
            "degree_v": int(self.degree_v),
            "control_points": np.asarray(self.control_points, dtype=float).tolist(),
            "weights": np.asarray(self.weights, dtype=float).tolist(),
            "knots_u": np.asarray(self.knots_u, dtype=float).tolist(),
            "knots_v": np.asarray(self.knots_v, dtype=float).tolist(),
        }

    @classmethod
    def from_data(cls, data):
        """A surface from :meth:`to_data`'s dict; InputError when it is not one."""
        try:
            surface = cls(
                degree_u=int(data["degree_u"]),
                degree_v=int(data["degree_v"]),
                control_points=np.asarray(data["control_points"], dtype=float),
                weights=np.asarray(data["weights"], dtype=float),
                knots_u=np.asarray(data["knots_u"], dtype=float),
                knots_v=np.asarray(data["knots_v"], dtype=float),
            )
        except (KeyError, TypeError, ValueError) as error:
            raise InputError(f"the stored surface is not NURBS data ({error}); store a NURBS surface") from None
        return surface


def _full_knots(knots: np.ndarray) -> np.ndarray:
    """OpenNURBS knots (n + p - 1,) -> the full knot vector (n + p + 1,): first and last knot repeated once more."""
    knots = np.asarray(knots, dtype=float)
    return np.concatenate([knots[:1], knots, knots[-1:]])


def _homogeneous(control_points: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Weighted control points (..., 4): (w*x, w*y, w*z, w)."""
    weights = np.asarray(weights, dtype=float)
    return np.concatenate([control_points * weights[..., None], weights[..., None]], axis=-1)


def _breakpoints(knots: np.ndarray, domain: Tuple[float, float]) -> np.ndarray:
    """Distinct knots inside the closed domain, the span boundaries (s + 1,)."""
    t0, t1 = domain
    unique = np.unique(np.asarray(knots, dtype=float))
    return unique[(unique >= t0) & (unique <= t1)]


def _rational_curve_derivatives(homogeneous: np.ndarray) -> np.ndarray:
    """Euclidean derivatives from homogeneous ones (Piegl & Tiller A4.2).

    Parameters
    ----------
    homogeneous : (d + 1, m, 4) float
        Derivatives 0..d of (w*x, w*y, w*z, w).

    Returns
    -------
    (d + 1, m, 3) float
    """
    a, w = homogeneous[..., :3], homogeneous[..., 3:]
    out = np.empty_like(a)
    for k in range(len(a)):
        v = a[k].copy()
        for i in range(1, k + 1):
            v -= comb(k, i) * w[i] * out[k - i]
        out[k] = v / w[0]
    return out


def _derivative_pairs(order: int):
    """(k, l) pairs of u- and v-derivative orders, by total order, u-first: (0,0), (1,0), (0,1), (2,0), (1,1), ..."""
    return [(k, total - k) for total in range(order + 1) for k in range(total, -1, -1)]


def _rational_surface_derivatives(homogeneous: dict, order: int) -> dict:
    """Euclidean surface derivatives from homogeneous ones (Piegl & Tiller A4.4).

    Parameters
    ----------
    homogeneous : dict (k, l) -> (m, 4) float
        Derivative d^(k+l) / du^k dv^l of (w*x, w*y, w*z, w), for k + l <= order.

    Returns
    -------
    dict (k, l) -> (m, 3) float
    """
    a = {key: value[:, :3] for key, value in homogeneous.items()}
    w = {key: value[:, 3:] for key, value in homogeneous.items()}
    out = {}
    for ku, kv in sorted(a, key=sum):
        v = a[ku, kv].copy()
        for j in range(1, kv + 1):
            v -= comb(kv, j) * w[0, j] * out[ku, kv - j]
        for i in range(1, ku + 1):
            v -= comb(ku, i) * w[i, 0] * out[ku - i, kv]
            for j in range(1, kv + 1):
                v -= comb(ku, i) * comb(kv, j) * w[i, j] * out[ku - i, kv - j]
        out[ku, kv] = v / w[0, 0]
    return out


def _check_knots(knots: np.ndarray, count: int, degree: int, what: str) -> None:
    """Raise InputError unless ``knots`` is a valid OpenNURBS knot list for ``count`` points of ``degree``."""
    if degree < 1:
        raise InputError(f"{what} has degree {degree}; use a degree of 1 or more")
    if count < degree + 1:
        raise InputError(f"{what} has {count} control points for degree {degree}; give at least {degree + 1}")
    if knots.shape != (count + degree - 1,):
        raise InputError(
            f"{what} has {knots.size} knots but {count} control points of degree {degree} need "
            f"{count + degree - 1} (OpenNURBS convention); check the knot list"
        )
    if not np.all(np.isfinite(knots)) or np.any(np.diff(knots) < 0):
        raise InputError(f"{what} has a decreasing or non-finite knot list; give non-decreasing finite knots")
    if not knots[count - 1] > knots[degree - 1]:
        raise InputError(f"{what} has an empty parameter domain; give knots that span a non-zero interval")


def _check_net(control_points: np.ndarray, weights: np.ndarray, what: str) -> None:
    """Raise InputError unless control points are finite (..., 3) and weights positive with matching shape."""
    if control_points.shape[-1:] != (3,) or not np.all(np.isfinite(control_points)):
        raise InputError(f"{what} control points must be finite 3D points; check the control net")
    if weights.shape != control_points.shape[:-1] or not np.all(np.isfinite(weights)) or np.any(weights <= 0):
        raise InputError(f"{what} needs one positive weight per control point; check the weights")


MAX_LENGTH_SPANS = 4096
"""Most spans :meth:`NurbsCurve.length` refines at once."""


class NurbsCurve:
    """Vectorised evaluation of a NURBS curve from its control points, weights and knots.

    Parameters are clipped to the domain.  Periodic curves are evaluated from
    their explicitly wrapped control points over the same domain.

    Parameters
    ----------
    data : NurbsCurveData
    """

    def __init__(self, data: NurbsCurveData):
        control_points = np.asarray(data.control_points, dtype=float)
        weights = np.asarray(data.weights, dtype=float)
        knots = np.asarray(data.knots, dtype=float)
        _check_net(control_points, weights, "NURBS curve")
        _check_knots(knots, len(control_points), int(data.degree), "NURBS curve")
        self.data = data
        self._degree = int(data.degree)
        self._knots = knots
        self._spline = BSpline(_full_knots(knots), _homogeneous(control_points, weights), self._degree)
        self._size = bbox_diagonal(control_points)
        self._magnitude = float(np.abs(control_points).max(initial=0.0))

    @property
    def domain(self) -> Tuple[float, float]:
        """(t0, t1): OpenNURBS domain ``knots[degree - 1], knots[n - 1]``."""
        n = len(self._knots) - self._degree + 1
        return float(self._knots[self._degree - 1]), float(self._knots[n - 1])

    @property
    def is_closed(self) -> bool:
        """True if start and end coincide to 1e-9 of the control polygon's bounding-box diagonal."""
        start, end = self.points(np.array(self.domain))
        return bool(np.linalg.norm(end - start) <= 1e-9 * self._size)

    def points(self, t) -> np.ndarray:
        """Points at parameters ``t``: scalar or (m,) -> (m, 3)."""
        return self.derivatives(t, order=0)[0]

    def derivatives(self, t, order: int = 2) -> np.ndarray:
        """Point and derivatives with respect to the parameter.

        Parameters
        ----------
        t : float or (m,) float
        order : int
            Highest derivative order.

        Returns
        -------
        (order + 1, m, 3) float
            Index 0 is the point, index d the d-th derivative.
        """
        t = np.clip(np.atleast_1d(np.asarray(t, dtype=float)), *self.domain)
        homogeneous = np.stack([self._spline(t, nu=d) for d in range(order + 1)])
        return _rational_curve_derivatives(homogeneous)

    def polyline_parameters(self, max_deviation: Optional[float] = None, min_points: int = 64) -> np.ndarray:
        """Increasing parameters whose points form a polyline within ``max_deviation`` of the curve.

        Every knot span starts with at least four segments (``min_points`` in all);
        each segment is probed at its quarter points and halved while a probe
        lies farther than 0.9 * ``max_deviation`` from its chord (the margin
        covers the offset of the true maximum from the probes on a cubic-shaped
        segment).

        Parameters
        ----------
        max_deviation : float, optional
            Model units; default 1e-7 x the control polygon's bounding-box diagonal.  Never below
        :data:`ROUNDING` x the largest coordinate (what doubles resolve there), and the
        halving stops at :data:`MAX_POLYLINE_SEGMENTS` segments, so a model far from the
        origin costs no more than one near it.
        min_points : int

        Returns
        -------
        (k,) float
            Starts at ``domain[0]`` and ends at ``domain[1]``.
        """
        tolerance = 0.9 * (1e-7 * self._size if max_deviation is None else float(max_deviation))
        tolerance = max(tolerance, ROUNDING * self._magnitude)
        breaks = _breakpoints(self._knots, self.domain)
        per_span = max(4, -(-(int(min_points) - 1) // (len(breaks) - 1)))
        fractions = np.linspace(0.0, 1.0, per_span + 1)[:-1]
        starts = (breaks[:-1, None] + np.diff(breaks)[:, None] * fractions).ravel()
        a, b = starts, np.append(starts[1:], breaks[-1])
        good = np.zeros(len(a), dtype=bool)
        for _ in range(60):
            todo = np.flatnonzero(~good)
            if todo.size == 0 or len(a) + todo.size > MAX_POLYLINE_SEGMENTS:
                break
            good[todo] = self._chord_deviation(a[todo], b[todo]) <= tolerance
            a, b, good = _split_segments(a, b, good)
        return np.append(a, b[-1])

    def polyline(self, max_deviation: Optional[float] = None, min_points: int = 64) -> np.ndarray:
        """Dense polyline along the curve whose chords deviate less than ``max_deviation`` from it.

        Returns
        -------
        (k, 3) float
            First point = start, last point = end; for a closed curve the last
            point is exactly the first.
        """
        points = self.points(self.polyline_parameters(max_deviation, min_points))
        if self.is_closed:
            points[-1] = points[0]
        return points

    def _chord_deviation(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Largest distance of the quarter points of segments [a, b] (s,) from their chords -> (s,)."""
        ends = self.points(np.concatenate([a, b]))
        start, end = ends[: len(a)], ends[len(a) :]
        probes = self.points((a[:, None] + (b - a)[:, None] * np.array([0.25, 0.5, 0.75])).ravel())
        probes = probes.reshape(len(a), 3, 3)
        chord = end - start
        length2 = np.maximum(np.einsum("ij,ij->i", chord, chord), np.finfo(float).tiny)
        s = np.clip(np.einsum("ikj,ij->ik", probes - start[:, None], chord) / length2[:, None], 0.0, 1.0)
        foot = start[:, None] + s[..., None] * chord[:, None]
        return np.linalg.norm(probes - foot, axis=-1).max(axis=1)

    def length(self) -> float:
        """Arc length: adaptive 16-point Gauss-Legendre per knot span on |C'| (relative accuracy ~1e-13)."""
        breaks = _breakpoints(self._knots, self.domain)
        a, b = breaks[:-1], breaks[1:]
        total = 0.0
        for _ in range(40):
            mid = 0.5 * (a + b)
            whole = self._speed_integral(a, b)
            halves = self._speed_integral(a, mid) + self._speed_integral(mid, b)
            estimate = total + halves.sum()
            done = np.abs(whole - halves) <= 1e-14 * max(estimate, np.finfo(float).tiny)
            # spans around a cusp (|C'| not smooth) never settle: stop splitting them after MAX_LENGTH_SPANS
            if np.count_nonzero(~done) * 2 > MAX_LENGTH_SPANS:
                return float(estimate)
            total += halves[done].sum()
            a, b = np.concatenate([a[~done], mid[~done]]), np.concatenate([mid[~done], b[~done]])
            if a.size == 0:
                break
        return float(total + self._speed_integral(a, b).sum())

    def _speed_integral(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Gauss-Legendre integral of |C'(t)| over each [a, b] (s,) -> (s,)."""
        half = 0.5 * (b - a)
        t = (0.5 * (a + b))[:, None] + half[:, None] * _GAUSS_X
        speed = np.linalg.norm(self.derivatives(t.ravel(), order=1)[1], axis=1).reshape(t.shape)
        return half * (speed @ _GAUSS_W)


ROUNDING = 64 * np.finfo(float).eps
"""Chord deviations below this fraction of the largest coordinate are rounding, not geometry."""

MAX_POLYLINE_SEGMENTS = 2**16
"""Most segments of a curve's dense polyline (a few thousand suffice on any drawn crease)."""


def _split_segments(a: np.ndarray, b: np.ndarray, good: np.ndarray):
    """Halve the segments [a, b] that are not ``good``; halves start unchecked.

    Returns
    -------
    a, b, good : (s',) arrays, still ordered along the parameter.
    """
    bad = ~good
    repeats = np.where(bad, 2, 1)
    first = np.cumsum(repeats) - repeats
    mid = 0.5 * (a + b)
    new_a, new_b = np.repeat(a, repeats), np.repeat(b, repeats)
    new_b[first[bad]] = mid[bad]
    new_a[first[bad] + 1] = mid[bad]
    return new_a, new_b, np.repeat(good, repeats)


class NurbsSurface:
    """Vectorised evaluation of a tensor-product NURBS surface.

    Parameters ``uv`` are clipped to the domain.

    Parameters
    ----------
    data : NurbsSurfaceData
    """

    def __init__(self, data: NurbsSurfaceData):
        control_points = np.asarray(data.control_points, dtype=float)
        weights = np.asarray(data.weights, dtype=float)
        if control_points.ndim != 3:
            raise InputError("NURBS surface control points must be a (nu, nv, 3) grid; check the control net")
        _check_net(control_points, weights, "NURBS surface")
        count_u, count_v = weights.shape
        self._knots_u = np.asarray(data.knots_u, dtype=float)
        self._knots_v = np.asarray(data.knots_v, dtype=float)
        _check_knots(self._knots_u, count_u, int(data.degree_u), "NURBS surface (u)")
        _check_knots(self._knots_v, count_v, int(data.degree_v), "NURBS surface (v)")
        self.data = data
        self._degree_u, self._degree_v = int(data.degree_u), int(data.degree_v)
        # u-direction spline whose coefficients are the homogeneous rows of the net (count_u, count_v, 4)
        self._spline_u = BSpline(_full_knots(self._knots_u), _homogeneous(control_points, weights), self._degree_u)
        self._basis_v = BSpline(_full_knots(self._knots_v), np.eye(count_v), self._degree_v)
        self._seeds = None

    @property
    def domain(self) -> Tuple[Tuple[float, float], Tuple[float, float]]:
        """((u0, u1), (v0, v1)), OpenNURBS domains of both directions."""
        pu, pv = self._degree_u, self._degree_v
        nu, nv = len(self._knots_u) - pu + 1, len(self._knots_v) - pv + 1
        return (
            (float(self._knots_u[pu - 1]), float(self._knots_u[nu - 1])),
            (float(self._knots_v[pv - 1]), float(self._knots_v[nv - 1])),
        )

    def points(self, uv) -> np.ndarray:
        """Points at parameters ``uv`` (m, 2) -> (m, 3)."""
        return self.derivatives(uv, order=0)[0]

    def derivatives(self, uv, order: int = 1) -> tuple:
        """Point and partial derivatives.

        Parameters
        ----------
        uv : (m, 2) float
        order : int
            Highest total derivative order.

        Returns
        -------
        tuple of (m, 3) float
            Ordered by total order, u first: order 1 -> (S, Su, Sv); order 2 ->
            (S, Su, Sv, Suu, Suv, Svv).
        """
        uv = self._clip(uv)
        rows = [self._spline_u(uv[:, 0], nu=d) for d in range(order + 1)]  # (m, count_v, 4) each
        basis = [self._basis_v(uv[:, 1], nu=d) for d in range(order + 1)]  # (m, count_v) each
        pairs = _derivative_pairs(order)
        homogeneous = {(ku, kv): np.einsum("mj,mjc->mc", basis[kv], rows[ku]) for ku, kv in pairs}
        euclidean = _rational_surface_derivatives(homogeneous, order)
        return tuple(euclidean[pair] for pair in pairs)

    def normals(self, uv) -> np.ndarray:
        """Unit normals Su x Sv / |Su x Sv| at ``uv`` (m, 2) -> (m, 3)."""
        return _unit_normals(*self.derivatives(uv, order=1)[1:])

    def closest_uv(self, points) -> np.ndarray:
        """Parameters of the closest surface points to ``points`` (m, 3) -> (m, 2).

        Seeded from the nearest of a parameter grid of samples (about 8 per knot
        span, at least 33 per direction), then refined by projected Newton
        iterations clamped to the domain until the step is below 1e-12 of the
        domain size.
        """
        if self._seeds is None:
            spans_u = len(_breakpoints(self._knots_u, self.domain[0])) - 1
            spans_v = len(_breakpoints(self._knots_v, self.domain[1])) - 1
            counts = (min(max(33, 8 * spans_u + 1), 257), min(max(33, 8 * spans_v + 1), 257))
            self._seeds = SampleGrid(self.points, self.domain, counts)
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        return closest_uv_newton(self.derivatives, self.domain, points, self._seeds.nearest(points))

    def _clip(self, uv) -> np.ndarray:
        """(m, 2) parameters clipped to the domain."""
        uv = np.asarray(uv, dtype=float).reshape(-1, 2)
        (u0, u1), (v0, v1) = self.domain
        return np.column_stack([np.clip(uv[:, 0], u0, u1), np.clip(uv[:, 1], v0, v1)])


def _unit_normals(su: np.ndarray, sv: np.ndarray) -> np.ndarray:
    """Unit vectors along Su x Sv, (m, 3)."""
    normals = np.cross(su, sv)
    return normals / np.linalg.norm(normals, axis=1, keepdims=True)


class SampleGrid:
    """A grid of surface samples with a k-d tree, to seed closest-point searches.

    Parameters
    ----------
    points : callable
        ``points(uv (m, 2)) -> (m, 3)``.
    domain : ((u0, u1), (v0, v1))
    counts : (int, int)
        Samples per direction, end parameters included.
    """

    def __init__(self, points: Callable, domain, counts: Tuple[int, int]):
        (u0, u1), (v0, v1) = domain
        u, v = np.meshgrid(np.linspace(u0, u1, counts[0]), np.linspace(v0, v1, counts[1]), indexing="ij")
        self.uv = np.column_stack([u.ravel(), v.ravel()])
        self.points = points(self.uv)
        self._tree = cKDTree(self.points)

    def nearest(self, points: np.ndarray) -> np.ndarray:
        """(m, 3) query points -> (m, 2) parameters of the nearest samples."""
        return self.uv[self._tree.query(points)[1]]


def closest_uv_newton(
    derivatives: Callable, domain, points: np.ndarray, uv: np.ndarray, tolerance: float = 1e-12, max_iterations=60
) -> np.ndarray:
    """Refine closest-point parameters by projected Newton iterations on (u, v).

    Minimises f = |S(u, v) - P|^2 / 2 with the full Hessian (second
    derivatives; Gauss-Newton where it is not positive definite), keeps a
    coordinate fixed where it sits on the domain boundary and the gradient
    points outwards, halves steps that would increase f, and stops a point when
    its step is below ``tolerance`` x the domain size in both directions.

    Parameters
    ----------
    derivatives : callable
        ``derivatives(uv (m, 2), order=2) -> (S, Su, Sv, Suu, Suv, Svv)``, each (m, 3).
    domain : ((u0, u1), (v0, v1))
    points : (m, 3) float
    uv : (m, 2) float
        Start parameters.

    Returns
    -------
    (m, 2) float
    """
    lower, upper = np.array(domain, dtype=float).T
    size = upper - lower
    uv = np.clip(np.array(uv, dtype=float).reshape(-1, 2), lower, upper)
    active = np.arange(len(uv))
    for _ in range(max_iterations):
        if active.size == 0:
            break
        step = _newton_step(derivatives, lower, upper, points[active], uv[active])
        new = _backtrack(derivatives, lower, upper, points[active], uv[active], step)
        moved = np.abs(new - uv[active]).max(axis=1) > tolerance * size.max()
        uv[active] = new
        active = active[moved]
    return uv


def _newton_step(derivatives: Callable, lower, upper, points: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """Projected Newton step (m, 2) for f = |S - P|^2 / 2."""
    s, su, sv, suu, suv, svv = derivatives(uv, order=2)
    r = s - points
    gu, gv = np.einsum("ij,ij->i", r, su), np.einsum("ij,ij->i", r, sv)
    guu, guv, gvv = (np.einsum("ij,ij->i", su, su), np.einsum("ij,ij->i", su, sv), np.einsum("ij,ij->i", sv, sv))
    huu = guu + np.einsum("ij,ij->i", r, suu)
    huv = guv + np.einsum("ij,ij->i", r, suv)
    hvv = gvv + np.einsum("ij,ij->i", r, svv)
    indefinite = (huu <= 0) | (huu * hvv - huv**2 <= 0)
    huu, huv, hvv = np.where(indefinite, guu, huu), np.where(indefinite, guv, huv), np.where(indefinite, gvv, hvv)
    eps = 1e-14 * (guu + gvv) + np.finfo(float).tiny
    huu, hvv = huu + eps, hvv + eps
    det = huu * hvv - huv**2
    du, dv = (huv * gv - hvv * gu) / det, (huv * gu - huu * gv) / det
    fix_u = ((uv[:, 0] <= lower[0]) & (gu > 0)) | ((uv[:, 0] >= upper[0]) & (gu < 0))
    fix_v = ((uv[:, 1] <= lower[1]) & (gv > 0)) | ((uv[:, 1] >= upper[1]) & (gv < 0))
    du = np.where(fix_u, 0.0, np.where(fix_v, -gu / huu, du))
    dv = np.where(fix_v, 0.0, np.where(fix_u, -gv / hvv, dv))
    return np.column_stack([du, dv])


def _backtrack(derivatives: Callable, lower, upper, points: np.ndarray, uv: np.ndarray, step: np.ndarray):
    """New clamped parameters uv + step, with steps halved (up to 30 times) where they increase the distance."""

    def distance2(at, target):
        d = derivatives(at, order=0)[0] - target
        return np.einsum("ij,ij->i", d, d)

    f0 = distance2(uv, points)
    allowance = 1e-12 * f0 + 1e-30
    new = np.clip(uv + step, lower, upper)
    worse = distance2(new, points) > f0 + allowance
    for _ in range(30):
        if not worse.any():
            break
        step[worse] *= 0.5
        new[worse] = np.clip(uv[worse] + step[worse], lower, upper)
        worse[worse] = distance2(new[worse], points[worse]) > f0[worse] + allowance[worse]
    new[worse] = uv[worse]
    return new


def _chord_parameters(points: np.ndarray) -> np.ndarray:
    """Chord-length parameters in [0, 1] of (k, ...) points along axis 0 (averaged over the other axes)."""
    steps = np.linalg.norm(np.diff(points, axis=0), axis=-1).reshape(len(points) - 1, -1)
    if np.any(steps <= 1e-12 * max(bbox_diagonal(points), np.finfo(float).tiny)):
        raise InputError("interpolation points contain consecutive duplicates; remove repeated points")
    cumulative = np.concatenate([np.zeros((1, steps.shape[1])), np.cumsum(steps, axis=0)])
    return (cumulative / cumulative[-1]).mean(axis=1)


def _check_interpolation_points(points, count: int, degree: int, what: str) -> None:
    """Raise InputError if there are too few points for the degree."""
    if degree < 1:
        raise InputError(f"{what} degree is {degree}; use a degree of 1 or more")
    if count < degree + 1:
        raise InputError(f"{what} needs at least {degree + 1} points for degree {degree}; give more points or lower it")


def interpolate_curve(points, degree: int = 3, closed: bool = False) -> NurbsCurveData:
    """A non-rational NURBS curve through ``points`` at chord-length parameters in [0, 1].

    Parameters
    ----------
    points : (k, 3) float
        Model units.  For ``closed=True`` the last point must equal the first.
    degree : int
    closed : bool
        Periodic interpolation; the result stores the wrapped control points
        (the last ``degree`` repeat the first) and ``periodic=True``.

    Returns
    -------
    NurbsCurveData
        Domain [0, 1]; point i is at the chord-length parameter of point i.
    """
    points = np.asarray(points, dtype=float)
    if points.ndim != 2 or points.shape[1] != 3 or not np.all(np.isfinite(points)):
        raise InputError("interpolation points must be a finite (k, 3) array; give 3D points")
    if closed and np.linalg.norm(points[-1] - points[0]) > 1e-9 * bbox_diagonal(points):
        raise InputError("closed interpolation needs the last point equal to the first; repeat the first point")
    _check_interpolation_points(points, len(points) - int(closed), int(degree), "curve interpolation")
    if closed:
        points = np.concatenate([points[:-1], points[:1]])
    params = _chord_parameters(points)
    spline = make_interp_spline(params, points, k=int(degree), bc_type="periodic" if closed else None)
    return NurbsCurveData(
        degree=int(degree),
        control_points=np.array(spline.c),
        weights=np.ones(len(spline.c)),
        knots=np.array(spline.t[1:-1]),
        periodic=bool(closed),
    )


def interpolate_surface(points, degree_u: int = 3, degree_v: int = 3) -> NurbsSurfaceData:
    """A non-rational tensor-product NURBS surface through a (nu, nv, 3) grid of points.

    Parameters along each direction are the chord-length parameters averaged
    over the grid's rows (Piegl & Tiller 9.2.5), in [0, 1].

    Parameters
    ----------
    points : (nu, nv, 3) float
        Model units; ``points[i, j]`` is reached at (u_i, v_j).
    degree_u, degree_v : int

    Returns
    -------
    NurbsSurfaceData
    """
    points = np.asarray(points, dtype=float)
    if points.ndim != 3 or points.shape[2] != 3 or not np.all(np.isfinite(points)):
        raise InputError("surface interpolation points must be a finite (nu, nv, 3) grid; give a grid of 3D points")
    _check_interpolation_points(points, points.shape[0], int(degree_u), "surface interpolation (u)")
    _check_interpolation_points(points, points.shape[1], int(degree_v), "surface interpolation (v)")
    along_u = make_interp_spline(_chord_parameters(points), points, k=int(degree_u), axis=0)
    along_v = make_interp_spline(_chord_parameters(points.transpose(1, 0, 2)), along_u.c, k=int(degree_v), axis=1)
    control_points = np.moveaxis(np.array(along_v.c), 0, 1)  # scipy keeps the spline axis first
    return NurbsSurfaceData(
        degree_u=int(degree_u),
        degree_v=int(degree_v),
        control_points=control_points,
        weights=np.ones(control_points.shape[:2]),
        knots_u=np.array(along_u.t[1:-1]),
        knots_v=np.array(along_v.t[1:-1]),
    )


def reverse_u(data: NurbsSurfaceData) -> NurbsSurfaceData:
    """The same surface with u reversed over the same domain (its normal flips)."""
    knots = np.asarray(data.knots_u, dtype=float)
    degree = int(data.degree_u)
    count = len(knots) - degree + 1
    t0, t1 = knots[degree - 1], knots[count - 1]
    return NurbsSurfaceData(
        degree_u=data.degree_u,
        degree_v=data.degree_v,
        control_points=np.asarray(data.control_points, dtype=float)[::-1].copy(),
        weights=np.asarray(data.weights, dtype=float)[::-1].copy(),
        knots_u=(t0 + t1) - knots[::-1],
        knots_v=np.asarray(data.knots_v, dtype=float).copy(),
    )
