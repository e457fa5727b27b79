"""A traced crease layout refined into the exact pleat nearest to it and to the target.

:func:`compas_curvefold.geometry.layout.crease_layout` traces where a pleat's
creases should run; this solves for them.  The exact solve of
:func:`compas_curvefold.exact.levels.develop_exact` runs on the layout's
strip mesh with the objective turned from the creases to the target: the
vertices are held only loosely to the traced curves (``crease`` weight
0.1) but firmly at their places along them (``slide`` 1.0: the rulings keep
joining points at equal arc length, as a strip mesh of the refined curves
joins them, so a fold of those curves starts on the refined pleat), no
edge, ruling or crease, shrinks below half its traced length, the
displacement from the traced curves is kept fair (``fairness`` 10: second
differences along every curve), and the whole sheet, vertices and face
centres, is pulled to the target surface (``surface`` 1.0,
``surface_vertices``), so the pleat is as shallow as the fold bound (every
crease folded at least ``folded_fold_min``) lets it be.  Without the fair
displacement the crease polylines keep the kinks of the coarse levels'
vertices (about 10 degrees near the ends on the strong hypar) and the spline written
through them ripples; with it they turn by less than a degree per vertex, and
the fold of the written curves (:func:`smooth_through`) lies within 1e-4 of
the diagonal of them on the strong hypar (8 to 24 creases) and within 1.5e-4
on the freeform saddle.
The strips still taper towards alternate ends (on the strong hypar to about
a tenth of their mean width): ``ExactSettings.width_min``, which this leaves
as given, bounds their width too, at the price of deeper folds and a pleat
farther from the target (measured on the strong hypar with 8 creases:
``width_min`` 0.7 keeps every strip above half its mean width, folds by
89 degrees and comes 2.2x closer to the target than a flat sheet, 4.9x
without).  The creases of the exact result are the refined layout: curves
along which the sheet folds exactly, developable to round-off, so that a
fold of them (``curvefold run``) finds the pleat where they are drawn.
"""

from dataclasses import dataclass
from dataclasses import replace
from typing import List

import numpy as np
from scipy.interpolate import make_interp_spline
from scipy.interpolate import make_smoothing_spline

from compas_curvefold.exact.levels import develop_exact
from compas_curvefold.exact.settings import ExactResult
from compas_curvefold.exact.settings import ExactSettings
from compas_curvefold.geometry.curves import CreaseCurve
from compas_curvefold.geometry.curves import prepare_creases
from compas_curvefold.mesh.strip import strip_mesh

REFINE_SETTINGS = dict(
    crease=0.1, slide=1.0, fairness=10.0, surface=1.0, surface_vertices=True, spacing_min=0.5, spacing_rulings=True
)
"""What :func:`refine_layout` changes in the given ExactSettings."""


def smooth_through(points, per_segment=8):
    """A dense polyline along a smoothing cubic spline of ``points`` (k, 3) at normalised chord-length parameters.

    The refined creases are polylines of the solve's vertices, whose finest
    level started from the coarser one interpolated linearly along the
    creases: their curvature ripples with the coarse vertices' spacing (by
    about 5e-5 of the diagonal on the freeform saddle).  An interpolating
    spline keeps the ripple, and the developable strip between two rippled
    creases swings its rulings back and forth (``curvefold check`` reads
    crossing rulings into it); the smoothing spline of every coordinate, its
    weight chosen by generalised cross-validation
    (``scipy.interpolate.make_smoothing_spline``), passes within 1e-4 of
    the diagonal of the vertices (4e-4 on the 11.6 % saddle) and leaves the
    ripple out.  A coordinate
    cross-validation cannot weigh (one that runs straight along the curve,
    as along a sheet edge in a coordinate plane: nothing to smooth), and
    every coordinate of fewer than five points, is interpolated.
    """
    chord = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
    chord = chord / chord[-1]
    samples = np.linspace(0.0, 1.0, per_segment * (len(points) - 1) + 1)

    def coordinate(values):
        if len(values) >= 5:
            try:
                return make_smoothing_spline(chord, values)(samples)
            except ValueError:  # scipy: "the problem is ill-posed" (no ripple to weigh)
                pass
        return make_interp_spline(chord, values, k=min(3, len(values) - 1))(samples)

    return np.column_stack([coordinate(points[:, j]) for j in range(3)])


@dataclass
class RefinedLayout:
    """The exact pleat of a layout.

    Attributes
    ----------
    curves : list of CreaseCurve
        Sheet edge, creases, sheet edge of the exact result, model units.
    solved : ExactResult
        The solve (its mesh is the folded pleat).
    """

    curves: List[CreaseCurve]
    solved: ExactResult


def refine_layout(curves, surface, divisions=32, settings=None, progress=None):
    """The exact pleat nearest to ``curves`` and ``surface``; its creases as the refined layout.

    Parameters
    ----------
    curves : list of CreaseCurve
        A traced layout (``Layout.curves``), in order.
    surface : target surface
    divisions : int
        Segments along every curve of the solve.
    settings : ExactSettings, optional
        Tolerances and the rest; :data:`REFINE_SETTINGS` replace its weights.
    progress : callable, optional
        As :func:`develop_exact`.

    Returns
    -------
    RefinedLayout
    """
    settings = replace(settings or ExactSettings(), **REFINE_SETTINGS)
    ordered = prepare_creases(curves)
    mesh = strip_mesh(ordered, divisions)
    solved = develop_exact(mesh, ordered, surface, settings, progress=progress)
    x = np.asarray(solved.mesh.vertices, dtype=float)
    refined = [CreaseCurve(smooth_through(x[row]), closed=c.closed, name=c.name) for row, c in zip(mesh.rows, ordered)]
    return RefinedLayout(refined, solved)
