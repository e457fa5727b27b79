"""Exact curved folds by construction: pleats made by reflecting a developable across planes.

Mitani & Igarashi's reflection construction (2011): a plane cuts a
developable strip along a planar crease; the part beyond the plane is
mirrored in it.  The mirror image is developable and meets the part before it
along the crease with equal geodesic curvature on both sides, so the fold is
exact.  Repeating the cut on the mirrored part gives a pleat.

Everything here is discrete and exact to round-off.  The generating surface
``P0`` is a polyhedral developable: a *cylinder* (rulings parallel to y
through a polyline profile in the x-z plane) or a *cone* (rulings from an
apex through that profile), whose planar facets between consecutive rulings
develop isometrically (cylinder: chord lengths of the profile; cone: the
angles between consecutive rulings).  In ``P0``'s frame every crease is the
cut of ``P0`` by a plane ``Pi'_k``, computed per ruling as a line-plane
intersection; the piece between creases k and k + 1 is placed by the isometry
``M_k = R'_1 R'_2 ... R'_k`` (``R'_i`` the reflection in ``Pi'_i``), because
mirroring piece k - 1 in ``M_{k-1}(Pi'_k)`` is ``M_{k-1} R'_k``.  Crease k
in space is ``M_{k-1}`` (= ``M_k``, it lies on ``Pi'_k``) of its cut points.

Each plane contains the crease direction of the middle facet and makes the
angle ``fold_k / 2`` with it, so crease k folds by exactly ``fold_k`` at its
middle edge; along the crease the fold grows with the profile's slope.  The
sense follows the FOLD convention of the strip mesh spanning the curves
(positive = valley), see :func:`pleat_mesh`.  A reflection turns the sheet
over: piece k shows ``P0``'s back when k is odd, so an alternating pleat
tilts all its planes the same way in ``P0``'s frame and its creases are
"parallel" curves in the developed sheet (all curving the same way).
"""

from dataclasses import dataclass
from typing import List

import numpy as np

from compas_curvefold.errors import InputError


@dataclass
class PleatConstruction:
    """A reflected pleat with everything needed to check it.

    Attributes
    ----------
    curves3d : list of (n + 1, 3) float
        Boundary, the creases, boundary; folded, model units.  Vertex j of
        every curve lies on ruling j of the generating surface.
    curves2d : list of (n + 1, 2) float
        The same curves in the developed sheet.
    fold_angles : list of (n,) float
        Signed fold angle of every edge of every curve, degrees (FOLD
        convention on :func:`pleat_mesh`; 0 on the boundaries).
    designed : (creases,) float
        The designed fold angle of every crease at its middle edge, degrees.
    planes : list of ((3,) float, float)
        ``(normal, offset)`` of the cutting planes in ``P0``'s frame (the
        boundaries' planes first and last).
    isometries : list of ((3, 3) float, (3,) float)
        ``(A, b)`` of ``M_k`` (x -> A x + b) for every strip k = 0 .. creases.
    kind : str
    """

    curves3d: List[np.ndarray]
    curves2d: List[np.ndarray]
    fold_angles: List[np.ndarray]
    designed: np.ndarray
    planes: list
    isometries: list
    kind: str


def _unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _generator(kind, width, curvature, segments, apex_distance):
    """Rulings of P0: base points b (n + 1, 3), unit directions d (n + 1, 3); development B (n + 1, 2), E (n + 1, 2)."""
    x = np.linspace(-0.5 * width, 0.5 * width, segments + 1)
    profile = np.column_stack([x, np.zeros_like(x), -0.5 * curvature * x**2])
    if kind == "cylinder":
        chord = np.linalg.norm(np.diff(profile, axis=0), axis=1)
        s = np.concatenate([[0.0], np.cumsum(chord)])
        s -= 0.5 * (s[segments // 2] + s[segments // 2 + 1])
        d = np.tile([0.0, 1.0, 0.0], (segments + 1, 1))
        return profile, d, np.column_stack([s, np.zeros_like(s)]), np.tile([0.0, 1.0], (segments + 1, 1))
    apex = np.array([0.0, -apex_distance, 0.0])
    d = _unit(profile - apex)
    step = np.arctan2(np.linalg.norm(np.cross(d[:-1], d[1:]), axis=1), np.einsum("ij,ij->i", d[:-1], d[1:]))
    phi = np.concatenate([[0.0], np.cumsum(step)])
    phi -= 0.5 * (phi[segments // 2] + phi[segments // 2 + 1])
    base = np.tile(apex, (segments + 1, 1))
    development = np.tile([0.0, -apex_distance], (segments + 1, 1))
    return base, d, development, np.column_stack([np.sin(phi), np.cos(phi)])


def _reflection(normal, offset):
    """(A, b) of the reflection in the plane normal . x = offset."""
    return np.eye(3) - 2.0 * np.outer(normal, normal), 2.0 * offset * normal


def _compose(first, second):
    """(A, b) of first o second (second applied first)."""
    a1, b1 = first
    a2, b2 = second
    return a1 @ a2, a1 @ b2 + b1


def construct_pleat(
    kind="cylinder",
    creases=7,
    fold=(50.0, -25.0),
    width=1.0,
    spacing=0.5,
    curvature=0.6,
    segments=255,
    apex_distance=3.0,
):
    """A pleat of reflected developable strips, exact to round-off.

    Parameters
    ----------
    kind : str
        "cylinder" or "cone".
    creases : int
        Number of fold creases (>= 1); the result has two boundary curves more.
    fold : float or sequence of float
        Designed fold angle of each crease at its middle edge, degrees, signed
        (FOLD convention: positive = valley); a sequence shorter than
        ``creases`` repeats, a single number alternates its sign.
    width : float
        Width of the generating surface's profile, model units.
    spacing : float
        Strip width along the middle ruling, model units.
    curvature : float
        Curvature of the parabolic profile z = -curvature x^2 / 2, 1 / model units.
    segments : int
        Facets of the generating surface (made odd, so one facet sits in the middle).
    apex_distance : float
        Cone only: distance of the apex from the profile, model units.

    Returns
    -------
    PleatConstruction

    Raises
    ------
    InputError
        Unknown kind, fewer than one crease, a fold outside (-180, 180), or
        creases that cross within the sheet (lower the folds or the curvature,
        or widen the spacing).
    """
    if kind not in ("cylinder", "cone"):
        raise InputError(f"unknown pleat kind {kind!r}; use 'cylinder' or 'cone'")
    creases = int(creases)
    if creases < 1:
        raise InputError(f"a pleat needs at least one crease, got {creases}")
    folds = np.atleast_1d(np.asarray(fold, dtype=float))
    if folds.size == 1:
        folds = np.array([folds[0], -folds[0]])
    folds = np.resize(folds, creases)
    if np.any(np.abs(folds) >= 180.0) or np.any(folds == 0.0):
        raise InputError("pleat fold angles must be non-zero and within (-180, 180) degrees")
    segments = int(segments) | 1
    base, direction, base2d, direction2d = _generator(kind, width, curvature, segments, apex_distance)
    m = segments // 2
    # The middle facet: its normal (front, +z), its ruling direction (beyond) and a point on its middle line.
    ell = _unit(direction[m] + direction[m + 1])
    normal = _unit(np.cross(base[m + 1] + direction[m + 1] - base[m] - direction[m], ell))
    origin = 0.5 * (base[m] + base[m + 1]) if kind == "cylinder" else base[m]
    start = 0.0 if kind == "cylinder" else apex_distance
    planes = []
    for k in range(creases + 2):
        # Piece k - 1 shows P0's back where k - 1 reflections (odd) turned it over, so in P0's frame
        # crease k tilts its plane by (-1)^(k - 1) fold_k / 2; the boundaries copy their neighbour's plane.
        c = min(max(k, 1), creases)
        half = np.radians(0.5 * folds[c - 1]) * (-1.0) ** (c - 1)
        plane_normal = np.cos(half) * normal - np.sin(half) * ell
        point = origin + (start + k * spacing) * ell
        planes.append((plane_normal, float(plane_normal @ point)))
    t = np.array([(offset - base @ n) / (direction @ n) for n, offset in planes])  # (creases + 2, n + 1)
    if np.any(np.diff(t, axis=0) <= 0.0) or (kind == "cone" and np.any(t <= 0.0)):
        raise InputError(
            "the pleat's creases cross within the sheet; lower the fold angles or the profile curvature, "
            "or widen the spacing"
        )
    cuts = base[None] + t[..., None] * direction[None]
    flat = base2d[None] + t[..., None] * direction2d[None]
    isometries = [(np.eye(3), np.zeros(3))]
    for k in range(1, creases + 1):
        isometries.append(_compose(isometries[-1], _reflection(*planes[k])))
    curves3d = []
    for k in range(creases + 2):
        a, b = isometries[min(k, creases)]
        curves3d.append(cuts[k] @ a.T + b)
    fold_angles = [np.zeros(segments)]
    for k in range(1, creases + 1):
        edge = np.diff(cuts[k], axis=0)
        facet = _unit(np.cross(edge, direction[:-1]))
        cosine = np.abs(facet @ planes[k][0])
        fold_angles.append(np.sign(folds[k - 1]) * 2.0 * np.degrees(np.arccos(np.clip(cosine, -1.0, 1.0))))
    fold_angles.append(np.zeros(segments))
    return PleatConstruction(
        curves3d=curves3d,
        curves2d=[f.copy() for f in flat],
        fold_angles=fold_angles,
        designed=folds.copy(),
        planes=planes,
        isometries=isometries,
        kind=kind,
    )


def reflected_pleat(kind="cylinder", creases=7, fold=(50.0, -25.0), **options):
    """A known exact curved fold: a pleat of reflected cylinders or cones.

    Parameters
    ----------
    kind : str
        "cylinder" or "cone".
    creases : int
        Fold creases; two boundary curves are added, first and last.
    fold : float or sequence of float
        Degrees at each crease's middle, signed (positive = valley), see
        :func:`construct_pleat`.
    **options
        ``width``, ``spacing``, ``curvature``, ``segments``, ``apex_distance``
        of :func:`construct_pleat`.

    Returns
    -------
    curves3d : list of (k, 3) float
        Boundary, ``creases`` folds, boundary, as folded, model units.
    curves2d : list of (k, 2) float
        The same in the developed sheet.
    fold_angles : list of (k - 1,) float
        Per curve, the signed fold angle of each of its edges, degrees (zeros
        on the boundaries).
    """
    built = construct_pleat(kind, creases, fold, **options)
    return built.curves3d, built.curves2d, built.fold_angles


def pleat_mesh(built):
    """The strip mesh of a construction: quads between consecutive curves at the generating rulings.

    Vertex (i, j) -- point j of curve i -- has index ``i * (n + 1) + j``;
    quad (i, j) is ``[(i, j), (i, j + 1), (i + 1, j + 1), (i + 1, j)]``,
    counter-clockwise in the flat sheet (flipped in x if needed), as
    :mod:`compas_curvefold.mesh` builds its strips.

    Returns
    -------
    folded : (n, 3) float
    flat : (n, 2) float
    faces : (f, 4) int
    """
    rows = len(built.curves3d)
    per = len(built.curves3d[0])
    folded = np.concatenate(built.curves3d)
    flat = np.concatenate(built.curves2d)
    index = np.arange(rows * per).reshape(rows, per)
    faces = np.stack(
        [index[:-1, :-1], index[:-1, 1:], index[1:, 1:], index[1:, :-1]],
        axis=-1,
    ).reshape(-1, 4)
    p = flat[faces]
    area = 0.5 * np.sum(p[:, :, 0] * np.roll(p[:, :, 1], -1, axis=1) - np.roll(p[:, :, 0], -1, axis=1) * p[:, :, 1])
    if area < 0:
        flat = flat * np.array([-1.0, 1.0])
    return folded, flat, faces


def midline_surface(built, columns=17, name="reflected-pleat midlines"):
    """A target surface for a construction: a cubic NURBS through its boundaries and its strips' midlines.

    Row 0 is the first boundary, rows 1 .. creases + 1 the midlines of the
    strips (each placed by its isometry), the last row the last boundary;
    ``columns`` rulings, evenly spread, sample every row.  The creases lie
    between the rows, off the surface by about a quarter of the strip width
    times the sine of half their fold.

    Returns
    -------
    compas_curvefold.surfaces.NurbsTargetSurface
    """
    from compas_curvefold.geometry.nurbs import interpolate_surface
    from compas_curvefold.geometry.surfaces import NurbsTargetSurface

    per = len(built.curves3d[0])
    pick = np.round(np.linspace(0, per - 1, int(columns))).astype(int)
    rows = [built.curves3d[0][pick]]
    for k, (a, b) in enumerate(built.isometries):
        before, after = _original(built, k)[pick], _original(built, k + 1)[pick]
        rows.append(0.5 * (before + after) @ a.T + b)
    rows.append(built.curves3d[-1][pick])
    return NurbsTargetSurface(interpolate_surface(np.stack(rows)), name=name)


def _original(built, k):
    """Curve k in P0's frame, (n + 1, 3)."""
    a, b = built.isometries[min(k, len(built.isometries) - 1)]
    return (built.curves3d[k] - b) @ a  # a is orthogonal: its inverse is its transpose
