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
doubling the divisions (:func:`division_levels`; a level whose untouched
quads are slivers, too few divisions for narrow oblique strips, is skipped):
the coarsest level runs phases 1 and 2 from two starts (and from deep pleated
starts when neither reaches the constraints or the result comes back
unfolded), every finer level starts from the level below interpolated along
the creases (:func:`prolong`; a developable mesh stays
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
   a refined level also after a few rejected steps in a row; it takes no
   step where the damping leaves none that could lower the objective by
   ``objective_tol``, as on the fine levels of large meshes).
3. **Final projection**: the quads' scales fixed afresh, Gauss-Newton on
   ``c`` alone with minimum-norm steps (damped only when a step does not
   lower the residual), until planarity
   and angle defects (measured as :mod:`compas_curvefold.metrics` does) and
   the holonomy meet their tolerances and the residual stops falling (or
   falls only slowly, where constraints are nearly dependent).

With planar quads, flat vertices and (on rings) trivial holonomy the folded
mesh is intrinsically flat, so laying it out face by face
(:func:`compas_curvefold.mesh.layout.lay_out_faces`, from :func:`layout_face`)
gives its isometric flat pattern without any relaxation.

A design whose creases lie on a doubly curved surface cannot be folded
exactly with its creases in place (Gauss-Bonnet): the constraints move the
creases off their curves as little as the (local) optimum allows, and
the report's ``crease_report`` (:mod:`compas_curvefold.metrics.harness`) says which creases move most.  How far
they must move depends on the creases' shape: at a folded crease the two
strips' tangent planes are mirror images in the crease's osculating plane,
so its normal curvature and its curvature within the sheet satisfy
``tan(fold / 2) = |k_n| / k_g``; a crease whose curvature in the sheet
vanishes (the inflections of a wave) must straighten out of a target that
bends it.
"""

import time
from dataclasses import replace

import numpy as np

from compas_curvefold.errors import InputError
from compas_curvefold.exact.constraints import Constraints
from compas_curvefold.exact.constraints import corner_sines
from compas_curvefold.exact.linalg import one_blas_thread
from compas_curvefold.exact.objective import Objective
from compas_curvefold.exact.phases import Level
from compas_curvefold.exact.phases import Log
from compas_curvefold.exact.phases import best_of
from compas_curvefold.exact.phases import feasible_at
from compas_curvefold.exact.phases import folded
from compas_curvefold.exact.phases import polish
from compas_curvefold.exact.phases import sound
from compas_curvefold.exact.settings import ExactResult
from compas_curvefold.exact.settings import ExactSettings
from compas_curvefold.geometry.curves import CreaseCurve
from compas_curvefold.geometry.vectors import cross_rows
from compas_curvefold.mesh.layout import isometric_layout
from compas_curvefold.mesh.layout import layout_face
from compas_curvefold.mesh.strip import strip_mesh
from compas_curvefold.mesh.topology import crease_edges
from compas_curvefold.mesh.topology import crease_hinges
from compas_curvefold.metrics.fidelity import crease_deviation_own
from compas_curvefold.metrics.fidelity import crease_polylines
from compas_curvefold.metrics.fidelity import flat_sheet_baseline
from compas_curvefold.metrics.fidelity import gain
from compas_curvefold.metrics.measures import dihedral_angles

_TINY = 1e-300


# Rejected SQP steps in a row after which a level refined from a coarser one stops (it starts near its optimum).
_PATIENCE = 3


# Rejected SQP steps in a row after which a solve from a deep pleated start stops.
_FOLDED_PATIENCE = 30


class _Scale:
    """Model positions <-> scaled positions (centred, divided by the design diagonal)."""

    def __init__(self, points):
        self.centre = 0.5 * (points.max(axis=0) + points.min(axis=0))
        self.diagonal = float(np.linalg.norm(points.max(axis=0) - points.min(axis=0)))

    def __call__(self, x, inverse=False):
        if inverse:
            return (np.asarray(x) - self.centre) / self.diagonal
        return self.centre + self.diagonal * np.asarray(x)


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
    normal = cross_rows(p[:, 2] - p[:, 0], p[:, 3] - p[:, 1])
    total = np.zeros_like(x)
    for corner in range(faces.shape[1]):
        np.add.at(total, faces[:, corner], normal)
    return total / np.maximum(np.linalg.norm(total, axis=1), _TINY)[:, None]


def _representative(meshes, convexity):
    """The levels from the coarsest whose untouched quads are convex, when the finest's are.

    Narrow strips whose rulings run obliquely (a pleat of many creases) turn
    into slivers or bow-ties when the divisions along them are too few for
    their width: such a level does not represent the sheet, and a solve started
    on it ends elsewhere.  Where even the finest level has such quads, all the
    levels are kept.
    """
    if corner_sines(meshes[-1].vertices, meshes[-1].faces).min() <= convexity:
        return meshes
    first = next(i for i, m in enumerate(meshes) if corner_sines(m.vertices, m.faces).min() > convexity)
    return meshes[first:]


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


def _nested(coarse, fine):
    """Every quad of the fine level lies in a quad of the coarse one (its divisions a multiple of the coarse's)."""
    return fine.divisions % coarse.divisions == 0


def _level(mesh, curves, scale, x, settings, surface, signs_from):
    """The :class:`Level` of ``mesh`` (untouched, model units): quad scales fixed at x, fold senses at signs_from."""
    rest = scale(mesh.vertices, inverse=True)
    signs = fold_senses(mesh, signs_from)
    objective = Objective(mesh, curves, rest, settings, surface, scale, signs)
    return Level(mesh, rest, Constraints(mesh, x), objective, settings)


@one_blas_thread
def develop_exact(mesh, curves, surface=None, settings=None, start=None, progress=None):
    """Make a strip mesh exactly developable while keeping its creases near their design curves.

    Without ``start`` the solve runs on a hierarchy of strip meshes on the
    same curves (:func:`division_levels` down to ``settings.coarsest``): the
    coarsest level is solved from the untouched mesh and its pleated copy,
    every finer level starts from the level below (:func:`prolong`) and
    goes on from there, and the final projection runs on the finest.  A
    level whose quads do not nest in the level below's (an odd number of
    divisions halved) ends at the SQP's tolerance; where the next level's do
    nest in its own, it is projected to round-off first, so that the
    nesting hands the finer level a developable start.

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
        levels = _representative(
            [strip_mesh(curves, d) for d in division_levels(mesh.divisions, settings.coarsest)[:-1]] + levels,
            settings.convexity,
        )
    first = levels[0]
    x0 = scale(first.vertices, inverse=True) if start is None else scale(_checked_start(start, mesh), inverse=True)
    progress = progress or (lambda i, total: None)
    log = Log(clock)

    def runs(starts, level_settings):
        return [(x, _level(first, scaled_curves, scale, x, level_settings, surface, x)) for x in starts]

    plain = [x0] + ([pleated_start(first, x0, settings.pleat)] if settings.pleat > 0 else [])
    x, mu, level = best_of(runs(plain, settings), log, settings.damping)
    if settings.fold_starts and _needs_deep_starts(level, x, first, scaled_curves):
        x, mu, level = _folded_solve(log, level, x0, x, mu, surface, runs)
    progress(1, len(levels))
    for index, (coarse, fine) in enumerate(zip(levels[:-1], levels[1:])):
        x = prolong(x, coarse, fine)
        fine_level = _level(fine, scaled_curves, scale, x, level.settings, surface, x)
        x, mu, level = best_of([(x, fine_level)], log, mu, _PATIENCE)
        if not _nested(coarse, fine) and index + 2 < len(levels) and _nested(fine, levels[index + 2]):
            x, _ = polish(level, log, x)
        progress(index + 2, len(levels))
    x, converged = polish(level, log, x)
    shape = scale(x)
    flat = isometric_layout(shape, mesh.faces, layout_face(mesh, shape))
    return ExactResult(
        mesh.with_vertices(shape),
        flat,
        log.history,
        log.iterations,
        bool(converged),
        time.perf_counter() - clock,
        level.settings,
        mu,
    )


def _needs_deep_starts(level, x, mesh, curves):
    """Whether the plain starts' result calls for deep pleated starts.

    It does when no plain start reached the constraints (a pleat whose strips
    are narrow or strongly tilted can lie beyond the reach of a shallow start's
    projection), or when the result came back unfolded and does not already
    follow the design (a developable target, onto which the sheet rolls).
    """
    if not feasible_at(level, x):
        return True
    return not folded(level, x) and _fidelity_gain(x, mesh, curves) < level.settings.folded_gain


def _fidelity_gain(x, mesh, curves):
    """The harness's ``fidelity_gain_rms`` of positions x: the flat sheet's rms crease deviation over theirs.

    Cheap enough to decide whether an unfolded result already follows the
    design (a developable target: the sheet rolls onto it) or deep pleats
    must be tried.  Scale-free, so the scaled positions and curves do.
    """
    design = [c.points for c in curves]
    own = crease_deviation_own(crease_polylines(x, mesh.edges, mesh.edge_curve, len(design)), design, 1.0)
    return gain(flat_sheet_baseline(design, 1.0)["flat_crease_rms"], own["crease_deviation_rms"]) or 0.0


def _folded_solve(log, unfolded, x0, x, mu, surface, runs):
    """Deep pleated starts when the plain ones failed: the folded result, or the plain one when none holds.

    Every tilt of ``fold_starts``, in both mountain/valley phases, is
    followed along the homotopy to the constraints (once more with
    ``homotopy_retry`` steps when the best result has a collapsed quad or a
    crease folded past ``fold_max``: a finer path keeps the quads convex)
    and optimised with the target surface in the objective
    (``folded_surface``) and the fold bound at ``folded_fold_min``.  The best
    sound one is kept when it is feasible and folded; its settings then
    solve the finer levels.

    Parameters
    ----------
    log : Log
    unfolded : Level
        The coarsest level the unfolded result ``x`` was found on (its
        settings are the solve's).
    x0 : (n, 3) float
        The scaled start of the solve.
    x : (n, 3) float
    mu : float
    surface : target surface or None
    runs : callable
        ``runs(starts, settings)``: the starts paired with their levels.

    Returns
    -------
    x : (n, 3) float
    mu : float
    level : Level
        The level the result was found on; its settings solve the finer levels.
    """
    settings = unfolded.settings
    folded_settings = replace(
        settings,
        surface=settings.folded_surface if surface is not None else 0.0,
        fold_min=settings.folded_fold_min,
        objective_tol=settings.folded_objective_tol,
    )
    deep = [pleated_start(unfolded.mesh, x0, sense * tilt) for tilt in settings.fold_starts for sense in (1.0, -1.0)]
    for steps in (settings.homotopy, settings.homotopy_retry):
        found, found_mu, level = best_of(runs(deep, folded_settings), log, settings.damping, _FOLDED_PATIENCE, steps)
        if feasible_at(level, found) and sound(level, found) and folded(level, found):
            return found, found_mu, level
        if not feasible_at(level, found) or sound(level, found):
            break  # a finer homotopy mends a collapsed quad, not a start that ends elsewhere
    return x, mu, unfolded


def fold_senses(mesh, x):
    """The sense (+1 or -1) of every hinge of :func:`crease_hinges`: the sign of its crease's mean dihedral at x."""
    hinges = crease_hinges(mesh)
    angle, _ = dihedral_angles(x, *hinges)
    curve = np.asarray(mesh.edge_curve)[crease_edges(mesh)]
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
