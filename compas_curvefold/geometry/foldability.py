"""What a design asks of a fold, before solving it.

A curved crease folded by an angle phi is compatible with the sheet on one
of its sides when that side's tangent plane and the mirror image of it in the
crease's osculating plane meet at phi (research note §2): with kappa_n and
kappa_g the crease's normal and geodesic curvature on that side,

    tan(phi / 2) = |kappa_n| / |kappa_g|.

:func:`check_design` measures both on the *target surface* (the design says
the sheet lies along it), so the fold angle it reports is what the design
asks of a crease whose neighbouring strip follows the target.  From them it
derives:

* per interior crease, the asked fold angle (min / median / max, degrees);
* spans that cannot fold: the crease barely curves within the sheet
  (|kappa_g| -> 0, e.g. the inflections of a wave) while the surface bends it
  (|kappa_n| well above zero), so the asked fold exceeds ``max_fold``;
* where kappa_n changes sign: the fold must pass through zero there and turn
  from mountain to valley;
* the mountain/valley sense each crease asks for (assuming the strip before it
  lies along the target: valley when kappa_n and kappa_g, both measured with
  the mesh's normal and towards the next crease, have the same sign) and
  whether consecutive creases alternate;
* strips that narrow: consecutive creases closer than ``narrow_ratio`` of
  their mean spacing (a warning: a solve may pinch such a strip, or not --
  tapered strips fold exactly, as the generated pleat layouts do), strips that
  pinch: closer than ``pinch_ratio`` of it (the harness's own pinch limit,
  ``ruling_min_ratio`` 0.05: the creases all but touch), and strips whose
  rulings would cross: a developable strip
  spanning two creases held in place has its rulings p(s) -> q(t) where the
  two tangents and q - p are coplanar (det[p', q', q - p] = 0); where t(s)
  stops increasing, neighbouring rulings cross inside the strip (where the
  two creases and the gap between them are coplanar to within
  ``planar_twist`` the strip is planar and any line across it is a ruling:
  the closest point stands in);
* the fold each crease needs *in place* (it and its neighbours where drawn,
  independent of the target): the angle between the tangent planes of those
  two developable strips, and whether they meet compatibly -- the crease's
  geodesic curvatures towards the two strips must be opposite (k_g equality,
  research note §2).  Where no ruling exists, or the mismatch is large, the
  creases must move for the sheet to fold.  On the reflected pleat of
  :mod:`compas_curvefold.construct` (a known exact fold) the in-place folds
  match the construction and the mismatch vanishes.

The target-based fold angle assumes the strip next to a crease lies along the
target; for a pleat whose target is a mean surface (through the strips'
middles) it says little -- the in-place figures are the ones to read there.

Curve derivatives come from a quintic interpolating spline through each
crease's dense polyline at its arc-length parameters; normals and closest
points from the surface.  Everything is vectorised; eight creases on a
built-in case take a few tens of milliseconds.
"""

import time
from dataclasses import dataclass
from dataclasses import field
from typing import List

import numpy as np
from scipy.interpolate import make_interp_spline
from scipy.spatial import cKDTree

from compas_curvefold.geometry.curves import CreaseCurve
from compas_curvefold.geometry.curves import prepare_creases

_TINY = 1e-300
_SPLINE_POINTS = 1024
"""Most polyline vertices a crease's spline interpolates (denser polylines are thinned)."""


def _plain(value):
    """A float for JSON: None for NaN."""
    value = float(value)
    return None if np.isnan(value) else value


@dataclass
class Span:
    """A stretch of a crease (or of a strip, measured along its first crease).

    Attributes
    ----------
    start, end : float
        Arc-length fractions of the crease, in [0, 1].
    points : (3, 3) float
        Start, middle and end point on the crease, model units.
    worst : float
        The worst value inside the span (degrees for fold spans, a ratio for gaps).
    note : str
        What the span is ("inflection", "steep", "gap", "crossing", ...).
    """

    start: float
    end: float
    points: np.ndarray
    worst: float
    note: str = ""

    def as_dict(self):
        """Plain data for ``report.json``."""
        return {
            "start": float(self.start),
            "end": float(self.end),
            "points": np.asarray(self.points, dtype=float).tolist(),
            "worst": float(self.worst),
            "note": self.note,
        }

    def percent(self):
        """``"42–47 %"``."""
        return f"{100 * self.start:.0f}–{100 * self.end:.0f} %"


@dataclass
class CreaseCheck:
    """What one interior crease asks for.

    Attributes
    ----------
    index : int
        Position in the ordered creases (0 and the last are the sheet's boundary).
    name : str
    length : float
        Model units.
    fractions : (m,) float
        Arc-length fractions of the samples.
    points : (m, 3) float
    kappa, kappa_n, kappa_g : (m,) float
        Space, normal and geodesic curvature, 1 / model units; kappa_n along
        the mesh's normal (the target normal turned so that T x (towards the
        next crease) agrees with it), kappa_g positive when the crease curves
        towards the next crease.
    fold : (m,) float
        Asked fold angle 2 atan(|kappa_n| / |kappa_g|), degrees in [0, 180].
    fold_min, fold_median, fold_max : float
        Degrees.
    sense : str
        "V", "M" or "F": the fold the crease asks for over at least two thirds
        of its length, else "M/V" (mixed).
    sense_share : float
        Fraction of the length asking for the commonest sense.
    unfoldable : list of Span
        Spans asking for more than ``max_fold``; ``note`` is "inflection" when
        kappa_g changes sign inside.
    sense_changes : list of Span
        Where kappa_n changes sign (zero-length spans at the crossing).
    in_place_fold : (m,) float
        The fold the crease needs if it and its neighbours stay where drawn:
        the signed angle between the tangent planes of the developable strips
        through it and each neighbour (their rulings from
        :func:`_strip_rulings`), degrees, FOLD convention; NaN where a strip
        has no ruling.  Independent of the target surface.
    in_place_share : float
        Share of samples where both strips have a ruling.
    in_place_min, in_place_median, in_place_max : float
        Of |in_place_fold|, degrees.
    in_place_sense : str
        "V", "M", "F" or "M/V", as ``sense``, from ``in_place_fold``.
    in_place_sense_share : float
    kg_mismatch : (m,) float
        |k_g(next strip) + k_g(previous strip)| / kappa: zero where the two
        in-place strips develop onto one sheet (the crease-compatibility
        condition); large where the crease must move to fold.
    kg_mismatch_max, kg_mismatch_median : float
    """

    index: int
    name: str
    length: float
    fractions: np.ndarray
    points: np.ndarray
    kappa: np.ndarray
    kappa_n: np.ndarray
    kappa_g: np.ndarray
    fold: np.ndarray
    fold_min: float
    fold_median: float
    fold_max: float
    sense: str
    sense_share: float
    unfoldable: List[Span] = field(default_factory=list)
    sense_changes: List[Span] = field(default_factory=list)
    in_place_fold: np.ndarray = None
    in_place_share: float = 0.0
    in_place_min: float = float("nan")
    in_place_median: float = float("nan")
    in_place_max: float = float("nan")
    in_place_sense: str = "F"
    in_place_sense_share: float = 0.0
    kg_mismatch: np.ndarray = None
    kg_mismatch_max: float = float("nan")
    kg_mismatch_median: float = float("nan")

    def as_dict(self):
        """Plain data for ``report.json``."""
        return {
            "index": self.index,
            "name": self.name,
            "length": float(self.length),
            "fold_min": self.fold_min,
            "fold_median": self.fold_median,
            "fold_max": self.fold_max,
            "kappa_max": float(np.max(self.kappa)),
            "kappa_n_max": float(np.max(np.abs(self.kappa_n))),
            "kappa_g_min": float(np.min(np.abs(self.kappa_g))),
            "sense": self.sense,
            "sense_share": float(self.sense_share),
            "unfoldable": [s.as_dict() for s in self.unfoldable],
            "sense_changes": [s.as_dict() for s in self.sense_changes],
            "in_place_share": float(self.in_place_share),
            "in_place_min": _plain(self.in_place_min),
            "in_place_median": _plain(self.in_place_median),
            "in_place_max": _plain(self.in_place_max),
            "in_place_sense": self.in_place_sense,
            "in_place_sense_share": float(self.in_place_sense_share),
            "kg_mismatch_max": _plain(self.kg_mismatch_max),
            "kg_mismatch_median": _plain(self.kg_mismatch_median),
        }


@dataclass
class StripCheck:
    """The strip between creases ``first`` and ``first + 1``.

    Attributes
    ----------
    first : int
    gap_min, gap_mean : float
        Smallest and mean distance from the first crease to the second, model units.
    gap_ratio : float
        gap_min / gap_mean.
    pinches : list of Span
        Where the gap falls below ``pinch_ratio`` of the mean (fractions along the first crease).
    narrows : list of Span
        Where it falls below ``narrow_ratio`` of the mean (a warning).
    ruling_angle_min : float
        Smallest angle between a ruling of the developable strip through both
        creases and the first crease, degrees (90 for a planar strip).
    crossings : list of Span
        Where those rulings cross.
    ruling_share : float
        Share of the first crease's samples from which such a ruling reaches
        the second crease near its closest point (the rest leave through an
        end of an open strip, or the strip twists away).
    """

    first: int
    gap_min: float
    gap_mean: float
    gap_ratio: float
    pinches: List[Span] = field(default_factory=list)
    narrows: List[Span] = field(default_factory=list)
    ruling_angle_min: float = 90.0
    crossings: List[Span] = field(default_factory=list)
    ruling_share: float = 1.0

    def as_dict(self):
        """Plain data for ``report.json``."""
        return {
            "first": self.first,
            "gap_min": float(self.gap_min),
            "gap_mean": float(self.gap_mean),
            "gap_ratio": float(self.gap_ratio),
            "pinches": [s.as_dict() for s in self.pinches],
            "narrows": [s.as_dict() for s in self.narrows],
            "ruling_angle_min": _plain(self.ruling_angle_min),
            "crossings": [s.as_dict() for s in self.crossings],
            "ruling_share": float(self.ruling_share),
        }


@dataclass
class FoldabilityReport:
    """The result of :func:`check_design`.

    Attributes
    ----------
    creases : list of CreaseCheck
        Interior creases, in order.
    strips : list of StripCheck
        Every strip, boundary strips included.
    alternates : bool
        Whether every pair of consecutive interior creases alternates.
    alternation : list of float
        Per pair of consecutive interior creases, the share of samples where
        they ask for opposite senses (matched by closest points): the senses of
        their in-place folds where both have them on at least a fifth of the
        samples, else the senses the target asks for.
    advice : list of str
        One line per problem, saying what to change.
    diagonal : float
        Bounding-box diagonal of the creases, model units.
    seconds : float
    settings : dict
    """

    creases: List[CreaseCheck]
    strips: List[StripCheck]
    alternates: bool
    alternation: List[float]
    advice: List[str]
    diagonal: float
    seconds: float
    settings: dict

    @property
    def foldable(self):
        """True when no crease has a span that cannot fold and no strip pinches or crosses."""
        return not any(c.unfoldable for c in self.creases) and not any(s.pinches or s.crossings for s in self.strips)

    @property
    def foldable_in_place(self):
        """:attr:`foldable`, and every strip has rulings with the creases where drawn, which meet compatibly."""
        tol = self.settings.get("mismatch_tol", 0.05)
        return (
            self.foldable
            and all(s.ruling_share >= 0.5 for s in self.strips)
            and all(c.in_place_share > 0 and c.kg_mismatch_max <= tol for c in self.creases)
        )

    def as_dict(self):
        """Plain data for report.json (no per-sample arrays)."""
        return {
            "foldable": self.foldable,
            "foldable_in_place": self.foldable_in_place,
            "alternates": self.alternates,
            "alternation": [float(a) for a in self.alternation],
            "diagonal": float(self.diagonal),
            "seconds": float(self.seconds),
            "settings": dict(self.settings),
            "creases": [c.as_dict() for c in self.creases],
            "strips": [s.as_dict() for s in self.strips],
            "advice": list(self.advice),
        }

    def lines(self):
        """Human-readable console lines."""
        out = [
            f"foldability: {len(self.creases)} interior creases, "
            f"{'foldable' if self.foldable else 'NOT foldable'}"
            f"{' in place' if self.foldable_in_place else (', not in place' if self.foldable else '')}, "
            f"senses {'alternate' if self.alternates else 'do not alternate'} ({self.seconds * 1e3:.0f} ms)"
        ]
        for c in self.creases:
            extra = []
            if c.unfoldable:
                extra.append("cannot fold at " + ", ".join(s.percent() for s in c.unfoldable))
            if c.sense_changes:
                extra.append("kn changes sign at " + ", ".join(f"{100 * s.start:.0f} %" for s in c.sense_changes))
            out.append(
                f"  crease {c.index}: asks {c.fold_min:5.1f} / {c.fold_median:5.1f} / {c.fold_max:5.1f} deg "
                f"(min/median/max), {c.sense} on {100 * c.sense_share:.0f} %"
                + ("; " + "; ".join(extra) if extra else "")
            )
            if c.in_place_share > 0:
                out.append(
                    f"      in place: {c.in_place_min:5.1f} / {c.in_place_median:5.1f} / {c.in_place_max:5.1f} deg, "
                    f"{c.in_place_sense} on {100 * c.in_place_sense_share:.0f} %, kg mismatch "
                    f"{c.kg_mismatch_median:.3f} median / {c.kg_mismatch_max:.3f} max "
                    f"(on {100 * c.in_place_share:.0f} % of the crease)"
                )
            else:
                out.append("      in place: no developable strips through it and its neighbours as drawn")
        if self.alternation:
            out.append(
                "  alternation of consecutive creases: "
                + ", ".join(f"{c.index}-{c.index + 1} {100 * a:.0f} %" for c, a in zip(self.creases, self.alternation))
            )
        for s in self.strips:
            extra = []
            if s.pinches:
                extra.append("pinches at " + ", ".join(p.percent() for p in s.pinches))
            elif s.narrows:
                extra.append("narrows at " + ", ".join(p.percent() for p in s.narrows))
            if s.crossings:
                extra.append("rulings cross at " + ", ".join(p.percent() for p in s.crossings))
            rulings = (
                f"rulings on {100 * s.ruling_share:.0f} %, at >= {s.ruling_angle_min:.1f} deg to crease {s.first}"
                if s.ruling_share > 0
                else "no developable strip joins them as drawn"
            )
            out.append(
                f"  strip {s.first}-{s.first + 1}: gap min/mean {s.gap_ratio:.2f}, {rulings}"
                + ("; " + "; ".join(extra) if extra else "")
            )
        out += [f"  advice: {a}" for a in self.advice] or ["  advice: none"]
        return out


# ---------------------------------------------------------------------------
# curve geometry
# ---------------------------------------------------------------------------


def _spline(curve):
    """Quintic interpolating spline through a crease's polyline at its arc-length parameters."""
    s, points = curve.arclength, curve.points
    keep = np.concatenate([[True], np.diff(s) > 1e-12 * max(curve.length, _TINY)])
    s, points = s[keep], points[keep]
    stride = int(np.ceil((len(s) - 1) / _SPLINE_POINTS))
    if stride > 1:  # every stride-th vertex (they lie on the curve) and the last one
        pick = np.unique(np.concatenate([np.arange(0, len(s), stride), [len(s) - 1]]))
        s, points = s[pick], points[pick]
    if curve.closed:
        points = points.copy()
        points[-1] = points[0]
        return make_interp_spline(s, points, k=5, bc_type="periodic")
    k = int(min(5, len(s) - 1))
    return make_interp_spline(s, points, k=k)


def curve_frames(curve, samples):
    """Samples of a crease: fractions (m,), points, first and second derivatives (m, 3) in arc length."""
    spline = _spline(curve)
    count = samples + 1 if curve.closed else samples
    s = np.linspace(0.0, curve.length, count)[:samples]
    return s / curve.length, spline(s), spline(s, 1), spline(s, 2)


def surface_curvatures(d1, d2, normals):
    """Space, normal and geodesic curvature of curves with derivatives d1, d2 (m, 3) against unit normals (m, 3).

    Parameter-independent: kappa = |r' x r''| / |r'|^3, kappa_n = r'' . n / |r'|^2,
    kappa_g = (r' x r'') . n / |r'|^3 (positive when the curve turns towards n x T).
    """
    speed = np.linalg.norm(d1, axis=1)
    cross = np.cross(d1, d2)
    kappa = np.linalg.norm(cross, axis=1) / speed**3
    kappa_n = np.einsum("ij,ij->i", d2, normals) / speed**2
    kappa_g = np.einsum("ij,ij->i", cross, normals) / speed**3
    return kappa, kappa_n, kappa_g


def asked_fold(kappa_n, kappa_g):
    """Fold angle 2 atan(|kappa_n| / |kappa_g|), degrees (180 where kappa_g = 0 and kappa_n != 0)."""
    return np.degrees(2.0 * np.arctan2(np.abs(kappa_n), np.abs(kappa_g)))


def _runs(mask, closed=False):
    """(start, stop) index pairs of the True runs of a boolean array (stop exclusive)."""
    mask = np.asarray(mask, dtype=bool)
    if not mask.any():
        return []
    padded = np.concatenate([[False], mask, [False]]).astype(int)
    edges = np.flatnonzero(np.diff(padded))
    runs = list(zip(edges[::2], edges[1::2]))
    if closed and len(runs) > 1 and runs[0][0] == 0 and runs[-1][1] == len(mask):
        first, last = runs[0], runs[-1]
        runs = [(last[0], first[1] + len(mask))] + runs[1:-1]
    return runs


def _span(run, fractions, points, values, worst, note):
    m = len(fractions)
    idx = np.arange(run[0], run[1]) % m
    start, end = fractions[idx[0]], fractions[idx[-1]]
    mid = idx[len(idx) // 2]
    return Span(float(start), float(end), points[[idx[0], mid, idx[-1]]].copy(), float(worst(values[idx])), note)


def _sign_changes(values, floor, closed):
    """Indices i where ``values`` changes sign between significant samples (|v| > floor) around i."""
    significant = np.flatnonzero(np.abs(values) > floor)
    if len(significant) < 2:
        return []
    pairs = list(zip(significant[:-1], significant[1:]))
    if closed:
        pairs.append((significant[-1], significant[0]))
    changes = []
    for a, b in pairs:
        if np.sign(values[a]) != np.sign(values[b]):
            between = np.arange(a, b + 1) if b > a else np.concatenate([np.arange(a, len(values)), np.arange(0, b + 1)])
            changes.append(int(between[np.argmin(np.abs(values[between]))]))
    return changes


# ---------------------------------------------------------------------------
# the check
# ---------------------------------------------------------------------------


def _strip_rulings(a_pts, a_tan, b_pts, b_tan, b_fractions, closed, planar_twist, reach=2.5):
    """Rulings of the developable strip through two creases held in place, from the samples of the first.

    A ruling from a(s) lands at b(t) where a'(s), b'(t) and b(t) - a(s) are
    coplanar; of the roots of det[a', b', b - a] along the second crease the
    one with the shortest ruling counts, if that is at most ``reach`` times
    the distance to the closest point.  Where both creases lie in one plane
    (|det| / |b - a| < ``planar_twist`` radians everywhere along the second)
    the closest point stands in: there every line across the strip is a
    ruling, and the roots of a determinant that small are the ripples of the
    sampled tangents, not rulings.

    Returns
    -------
    t : (m,) float
        Landing parameters, fractions of the second crease.
    valid : (m,) bool
        Where a ruling was found.
    angle : (m,) float
        Angle between the ruling and the first crease, degrees.
    ruling : (m, 3) float
        Ruling vectors b(t) - a(s), model units.
    """
    gap = b_pts[None, :, :] - a_pts[:, None, :]  # (m, n, 3)
    dist = np.linalg.norm(gap, axis=2)
    cross_ab = np.cross(a_tan[:, None, :], b_tan[None, :, :])  # (m, n, 3)
    f = np.einsum("mni,mni->mn", cross_ab, gap) / np.maximum(dist, _TINY)
    nearest = np.argmin(dist, axis=1)
    planar = np.all(np.abs(f) < planar_twist, axis=1)
    change = f[:, :-1] * f[:, 1:] < 0
    frac = f[:, :-1] / np.where(change, f[:, :-1] - f[:, 1:], 1.0)
    j = np.arange(f.shape[1] - 1)[None, :] + np.where(change, frac, 0.0)
    # Of the roots, the shortest ruling counts (far roots belong to other developables through both
    # creases); none counts when it is much longer than the gap (the ruling leaves through an end).
    length = np.where(change, (1.0 - frac) * dist[:, :-1] + frac * dist[:, 1:], np.inf)
    pick = np.argmin(length, axis=1)
    rows = np.arange(len(a_pts))
    valid = (length[rows, pick] <= reach * dist[rows, nearest]) | planar
    index = np.where(planar | ~valid, nearest, j[rows, pick])
    lo = np.clip(np.floor(index).astype(int), 0, len(b_pts) - 1)
    hi = np.clip(lo + 1, 0, len(b_pts) - 1)
    w = (index - lo)[:, None]
    ruling = (1 - w) * b_pts[lo] + w * b_pts[hi] - a_pts
    sin = np.linalg.norm(np.cross(a_tan, ruling), axis=1) / np.maximum(np.linalg.norm(ruling, axis=1), _TINY)
    angle = np.degrees(np.arcsin(np.clip(sin, 0.0, 1.0)))
    t = np.interp(index, np.arange(len(b_fractions)), b_fractions)
    return t, valid, angle, ruling


def in_place_folds(tangents, d1, d2, ahead, behind, floor=0.0):
    """Fold angles and geodesic-curvature mismatch at a crease whose two strips have rulings ``ahead`` and ``behind``.

    Parameters
    ----------
    tangents : (m, 3) float
        Unit tangents of the crease.
    d1, d2 : (m, 3) float
        First and second derivatives of the crease.
    ahead, behind : (m, 3) float
        Ruling vectors into the next strip and into the previous one.
    floor : float
        Curvature (1 / model units) below which the crease counts as
        straight: the mismatch is measured against at least this, so that
        it says nothing where a nearly straight crease's curvature, and with
        it the ratio, is round-off.

    Returns
    -------
    fold : (m,) float
        Signed fold angle between the two strips' tangent planes, degrees
        (FOLD convention for a mesh whose normal is T x (towards the next
        crease): positive = valley).
    mismatch : (m,) float
        |k_g(ahead) + k_g(behind)| / max(kappa, floor): the two strips' geodesic curvatures
        of the crease, measured towards each strip, must be opposite for both
        strips to develop onto one flat sheet (0 for an exact fold).
    """
    speed2 = np.einsum("ij,ij->i", d1, d1)
    curvature = (d2 - np.einsum("ij,ij->i", d2, tangents)[:, None] * tangents) / speed2[:, None]
    kappa = np.linalg.norm(curvature, axis=1)

    def across(r):
        w = r - np.einsum("ij,ij->i", r, tangents)[:, None] * tangents
        return w / np.maximum(np.linalg.norm(w, axis=1, keepdims=True), _TINY)

    w_ahead, w_behind = across(ahead), across(behind)
    normal = np.cross(tangents, w_ahead)
    opening = np.arccos(np.clip(np.einsum("ij,ij->i", w_ahead, w_behind), -1.0, 1.0))
    sign = -np.sign(np.einsum("ij,ij->i", w_behind, normal))
    fold = sign * np.degrees(np.pi - opening)
    kg_sum = np.einsum("ij,ij->i", curvature, w_ahead) + np.einsum("ij,ij->i", curvature, w_behind)
    return fold, np.abs(kg_sum) / np.maximum(kappa, max(floor, _TINY))


def check_design(
    curves,
    surface,
    samples=256,
    max_fold=150.0,
    pinch_ratio=0.05,
    narrow_ratio=0.5,
    planar_twist=1e-3,
    curvature_floor=0.02,
    alternation_share=0.9,
    mismatch_tol=0.05,
):
    """What a design asks of a fold.

    Parameters
    ----------
    curves : list of CreaseCurve or (k, 3) arrays
        The design creases in any order and orientation (ordered with
        :func:`compas_curvefold.curves.prepare_creases`; the first and last are
        the sheet's boundary).
    surface : target surface
        ``closest_uv`` and ``normals`` (``compas_curvefold.surfaces``).
    samples : int
        Samples per crease, evenly spaced in arc length.
    max_fold : float
        Degrees: a crease asking for more cannot fold there.
    pinch_ratio : float
        A strip pinches where its width falls below this fraction of its mean
        (0.05, as the harness's ``ruling_min_ratio`` limit).
    narrow_ratio : float
        A strip narrows (a warning, not a verdict) where its width falls below
        this fraction of its mean.
    planar_twist : float
        Radians: a strip whose creases' tangents and the gap between them are
        coplanar to within this along the whole second crease is planar there
        (1e-3: drawn curved-crease strips measure 0.03-0.2, the nearly
        straight creases of a pleat on a hypar's asymptotic lines 2e-4-5e-4).
    curvature_floor : float
        |kappa_n| x diagonal below this counts as zero (no bending by the
        surface), and kappa x diagonal below it as straight (the in-place
        mismatch is measured against at least this curvature).
    alternation_share : float
        Consecutive creases alternate when they ask for opposite senses on at
        least this share of their (closest-point matched) samples.
    mismatch_tol : float
        Largest geodesic-curvature mismatch (relative to kappa) an in-place
        fold may have before the advice says the crease must move.

    Returns
    -------
    FoldabilityReport
    """
    clock = time.perf_counter()
    curves = [c if isinstance(c, CreaseCurve) else CreaseCurve(np.asarray(c, dtype=float)) for c in curves]
    ordered = prepare_creases(curves)
    closed = ordered[0].closed
    allpts = np.concatenate([c.points for c in ordered])
    diagonal = float(np.linalg.norm(allpts.max(axis=0) - allpts.min(axis=0)))
    floor = curvature_floor / diagonal
    sampled = [curve_frames(c, samples) for c in ordered]
    tangents = [d1 / np.linalg.norm(d1, axis=1, keepdims=True) for _, _, d1, _ in sampled]
    trees = [cKDTree(p) for _, p, _, _ in sampled]

    def rulings(i, j):
        return _strip_rulings(
            sampled[i][1], tangents[i], sampled[j][1], tangents[j], sampled[j][0], closed, planar_twist
        )

    ahead = [rulings(i, i + 1) for i in range(len(ordered) - 1)]
    behind = [None] + [rulings(i, i - 1) for i in range(1, len(ordered))]

    checks, senses = [], []
    for i in range(1, len(ordered) - 1):
        fractions, points, d1, d2 = sampled[i]
        towards = sampled[i + 1][1][trees[i + 1].query(points)[1]] - points
        normals = surface.normals(surface.closest_uv(points))
        side = np.einsum("ij,ij->i", np.cross(d1, towards), normals)
        if np.median(side) < 0:
            normals = -normals
        kappa, kappa_n, kappa_g = surface_curvatures(d1, d2, normals)
        fold = asked_fold(kappa_n, kappa_g)
        unfoldable = []
        bent = np.abs(kappa_n) > floor
        for run in _runs((fold > max_fold) & bent, closed):
            idx = np.arange(run[0], run[1]) % samples
            inflects = np.any(np.diff(np.sign(kappa_g[idx])) != 0) or np.min(np.abs(kappa_g[idx])) < 1e-9 / diagonal
            unfoldable.append(_span(run, fractions, points, fold, np.max, "inflection" if inflects else "steep"))
        changes = []
        for k in sorted(_sign_changes(kappa_n, floor, closed)):
            changes.append(Span(float(fractions[k]), float(fractions[k]), points[[k, k, k]].copy(), 0.0, "kn = 0"))
        product = np.sign(kappa_n * kappa_g) * (fold >= 0.5)
        senses.append(product)
        label, share = _sense(product)
        both = ahead[i][1] & behind[i][1]
        in_place, mismatch = in_place_folds(tangents[i], d1, d2, ahead[i][3], behind[i][3], floor)
        in_place[~both], mismatch[~both] = np.nan, np.nan
        magnitude = np.abs(in_place[both])
        in_label, in_share = _sense(np.where(both, np.sign(in_place) * (np.abs(in_place) >= 0.5), 0.0)[both])
        checks.append(
            CreaseCheck(
                index=i,
                name=ordered[i].name,
                length=ordered[i].length,
                fractions=fractions,
                points=points,
                kappa=kappa,
                kappa_n=kappa_n,
                kappa_g=kappa_g,
                fold=fold,
                fold_min=float(fold.min()),
                fold_median=float(np.median(fold)),
                fold_max=float(fold.max()),
                sense=label,
                sense_share=share,
                unfoldable=unfoldable,
                sense_changes=changes,
                in_place_fold=in_place,
                in_place_share=float(both.mean()),
                in_place_min=float(magnitude.min()) if both.any() else float("nan"),
                in_place_median=float(np.median(magnitude)) if both.any() else float("nan"),
                in_place_max=float(magnitude.max()) if both.any() else float("nan"),
                in_place_sense=in_label,
                in_place_sense_share=in_share,
                kg_mismatch=mismatch,
                kg_mismatch_max=float(np.nanmax(mismatch)) if both.any() else float("nan"),
                kg_mismatch_median=float(np.nanmedian(mismatch)) if both.any() else float("nan"),
            )
        )

    strips = []
    for i in range(len(ordered) - 1):
        fractions, points = sampled[i][0], sampled[i][1]
        gap = trees[i + 1].query(points)[0]
        mean = float(gap.mean())
        ratio = gap / max(mean, _TINY)
        pinches = [_span(r, fractions, points, ratio, np.min, "gap") for r in _runs(ratio < pinch_ratio, closed)]
        narrows = [_span(r, fractions, points, ratio, np.min, "gap") for r in _runs(ratio < narrow_ratio, closed)]
        t, valid, angle, _ = ahead[i]
        crossing = _crossings(t, valid, closed)
        crossings = [_span(r, fractions, points, angle, np.min, "crossing") for r in _runs(crossing, closed)]
        strips.append(
            StripCheck(
                first=i,
                gap_min=float(gap.min()),
                gap_mean=mean,
                gap_ratio=float(gap.min() / max(mean, _TINY)),
                pinches=pinches,
                narrows=narrows,
                ruling_angle_min=float(angle[valid].min()) if valid.any() else float("nan"),
                crossings=crossings,
                ruling_share=float(valid.mean()),
            )
        )

    alternation = []
    for a in range(len(checks) - 1):
        across = trees[a + 2].query(checks[a].points)[1]
        first, second = checks[a].in_place_fold, checks[a + 1].in_place_fold[across]
        both = np.isfinite(first) & np.isfinite(second) & (np.abs(first) >= 0.5) & (np.abs(second) >= 0.5)
        if both.mean() >= 0.2:  # the folds the creases need in place, where both strips have rulings
            sa, sb = np.sign(first[both]), np.sign(second[both])
        else:  # the folds the target asks for
            sa, sb = senses[a], senses[a + 1][across]
            folded = (sa != 0) & (sb != 0)
            sa, sb = sa[folded], sb[folded]
        alternation.append(float(np.mean(sa != sb)) if len(sa) else 0.0)
    alternates = all(a >= alternation_share for a in alternation)
    report = FoldabilityReport(
        creases=checks,
        strips=strips,
        alternates=alternates,
        alternation=alternation,
        advice=[],
        diagonal=diagonal,
        seconds=0.0,
        settings={
            "samples": samples,
            "max_fold": max_fold,
            "pinch_ratio": pinch_ratio,
            "narrow_ratio": narrow_ratio,
            "planar_twist": planar_twist,
            "curvature_floor": curvature_floor,
            "alternation_share": alternation_share,
            "mismatch_tol": mismatch_tol,
        },
    )
    report.advice = _advice(report)
    report.seconds = time.perf_counter() - clock
    return report


def _sense(signs):
    """("V" | "M" | "F" | "M/V", share of the commonest) from per-sample signs (+1 valley, -1 mountain, 0 flat)."""
    signs = np.asarray(signs)
    if signs.size == 0:
        return "F", 0.0
    shares = {"V": np.mean(signs > 0), "M": np.mean(signs < 0), "F": np.mean(signs == 0)}
    sense = max(shares, key=shares.get)
    share = float(shares[sense])
    return (sense if share >= 2.0 / 3.0 else "M/V"), share


def _crossings(t, valid, closed):
    """Samples where the landing parameter t stops increasing (neighbouring rulings cross)."""
    step = np.diff(t)
    if closed:
        step = (step + 0.5) % 1.0 - 0.5
    # A local reversal is a crossing; a jump (the ruling switched to another branch) is not.
    bad = (step < 0) & (step > -0.1) & valid[:-1] & valid[1:]
    mask = np.zeros(len(t), dtype=bool)
    mask[:-1] |= bad
    mask[1:] |= bad
    return mask


def _advice(report):
    lines = []
    for c in report.creases:
        for s in c.unfoldable:
            if s.note == "inflection":
                lines.append(
                    f"crease {c.index} inflects at {s.percent()} of its length where the surface bends it "
                    f"(asks up to {s.worst:.0f} deg): straighten it there or move it where the surface is flat along it"
                )
            else:
                lines.append(
                    f"crease {c.index} asks for folds up to {s.worst:.0f} deg at {s.percent()} of its length: "
                    f"curve it more within the sheet there or move it where the surface bends it less"
                )
        if c.sense_changes:
            where = ", ".join(f"{100 * s.start:.0f}" for s in c.sense_changes)
            lines.append(
                f"crease {c.index} turns between mountain and valley at {where} % of its length (the surface bends "
                f"it the other way there, its fold passes through zero): accept the flat points or shift it off "
                f"the surface's asymptotic directions"
            )
    tol = report.settings["mismatch_tol"]
    for c in report.creases:
        if c.in_place_share > 0 and c.kg_mismatch_max > tol:
            lines.append(
                f"crease {c.index} cannot fold where it is drawn: the strips on its two sides bend it in the sheet "
                f"by amounts differing by up to {100 * c.kg_mismatch_max:.0f} % of its curvature; expect the solver "
                f"to move it, or redraw it and its neighbours as a pleat of reflected strips"
            )
    share = report.settings["alternation_share"]
    for a, b, alt in zip(report.creases[:-1], report.creases[1:], report.alternation):
        if alt < share:
            lines.append(
                f"creases {a.index} and {b.index} ask for the same fold sense on {100 * (1 - alt):.0f} % of their "
                f"length: for an alternating pleat, curve one of them the other way within the sheet there"
            )
    for s in report.strips:
        for p in s.pinches:
            lines.append(
                f"creases {s.first} and {s.first + 1} come within {p.worst:.2f} of their mean spacing at "
                f"{p.percent()} of crease {s.first}: the strip pinches; spread them apart there"
            )
        for p in [] if s.pinches else s.narrows:
            lines.append(
                f"creases {s.first} and {s.first + 1} come within {p.worst:.2f} of their mean spacing at "
                f"{p.percent()} of crease {s.first}: a fold may pinch the strip there (the report's "
                f"ruling_min_ratio says); if it does, spread them apart there"
            )
        if s.ruling_share < 0.5:
            lines.append(
                f"no developable strip joins creases {s.first} and {s.first + 1} as drawn on "
                f"{100 * (1 - s.ruling_share):.0f} % of crease {s.first}: one of them must move off its curve "
                f"(or the target must bend less across the strip)"
            )
        if s.crossings:
            lines.append(
                f"the strip between creases {s.first} and {s.first + 1} would need crossing rulings at "
                f"{', '.join(p.percent() for p in s.crossings)} of crease {s.first}: make the two creases' "
                f"curvatures more alike there or widen the strip"
            )
    return lines


def curvedness(curves):
    """Max distance of the curves' points from their joint best-fit plane / their bounding-box diagonal.

    What an unfolded flat sheet would score as crease deviation (DESIGN.md §3).

    Parameters
    ----------
    curves : list of CreaseCurve or (k, 3) arrays
    """
    points = np.concatenate([np.asarray(getattr(c, "points", c), dtype=float) for c in curves])
    centre = points.mean(axis=0)
    normal = np.linalg.svd(points - centre, full_matrices=False)[2][2]
    diagonal = float(np.linalg.norm(points.max(axis=0) - points.min(axis=0)))
    return float(np.abs((points - centre) @ normal).max() / diagonal)
