"""The interactive path of the exact solve: warm updates from the previous solution, on the finest level only.

A designer dragging a slider changes the design a little from one solve to
the next.  The previous folded mesh still meets every constraint (planarity
and angle sums do not depend on the design), so a warm update needs no
projection, no coarse levels and no second start: a few SQP steps towards
the changed design curves (:func:`~compas_curvefold.exact.phases.optimise`)
and the final projection (:func:`~compas_curvefold.exact.phases.polish`),
then the flat layout with one refinement step (one Gauss-Newton step brings
its lengths to round-off; a second finds nothing to gain),
with the constraint rows, the objective's sparsity patterns and foot-point
hints and the symbolic analyses of the linear systems
(:class:`~compas_curvefold.exact.linalg.Factoriser`) kept from the previous
call.  The mountain/valley senses, the settings of the finest level (those of
a deep pleated start, when the cold solve kept one) and the SQP damping carry
over too, so the fold stays the same fold.
"""

import threading
import time
from collections import OrderedDict
from dataclasses import replace

import numpy as np

from compas_curvefold.exact.constraints import Constraints
from compas_curvefold.exact.levels import _Scale
from compas_curvefold.exact.levels import develop_exact
from compas_curvefold.exact.levels import fold_senses
from compas_curvefold.exact.linalg import Factoriser
from compas_curvefold.exact.linalg import one_blas_thread
from compas_curvefold.exact.objective import Objective
from compas_curvefold.exact.phases import Level
from compas_curvefold.exact.phases import Log
from compas_curvefold.exact.phases import optimise
from compas_curvefold.exact.phases import polish
from compas_curvefold.exact.phases import sound
from compas_curvefold.exact.settings import ExactResult
from compas_curvefold.exact.settings import ExactSettings
from compas_curvefold.geometry.curves import CreaseCurve
from compas_curvefold.mesh.layout import counter_clockwise
from compas_curvefold.mesh.layout import lay_out_faces
from compas_curvefold.mesh.layout import layout_face
from compas_curvefold.mesh.layout import refine_layout

LIVE_STEPS = 2
"""SQP tries of a warm update (accepted or not) before the final projection."""


LIVE_CORNER = 1.0
"""Weight of the corner bound (``ExactSettings.corner``) in a warm update: its SQP slides along the convexity limit."""


LIVE_REACH = 0.1
"""A design whose divided curves moved farther than this fraction of their diagonal is solved cold."""


class LiveSolver:
    """Exact solves of a design that changes a little from call to call, each warm-started from the last.

    The first :meth:`update`, and any whose mesh has another topology, whose
    design moved farther than ``reach`` or whose warm update does not meet
    the tolerances with sound quads, is a cold solve
    (:func:`~compas_curvefold.exact.levels.develop_exact`); the others are
    warm (module docstring).  Updates are serialised by a lock, so one
    solver may serve several threads.

    Parameters
    ----------
    settings : ExactSettings, optional
    steps : int
        SQP tries of a warm update.
    reach : float
        Largest move of a vertex of the untouched mesh (the design curves
        divided), as a fraction of its diagonal, that is updated warm.

    Attributes
    ----------
    result : ExactResult or None
        The last update's result.
    warm : bool
        The last update was warm.
    """

    def __init__(self, settings=None, steps=LIVE_STEPS, reach=LIVE_REACH):
        self.settings = settings or ExactSettings()
        self.settings.check()
        self.steps, self.reach = int(steps), float(reach)
        self.result = None
        self.warm = False
        self._key = self._design = self._constraints = self._factoriser = self._objective = None
        self._lock = threading.Lock()

    @one_blas_thread
    def update(self, mesh, curves, surface=None, layout=True):
        """The exact solve of ``mesh`` on ``curves``: warm from the last result where it can be.

        Parameters
        ----------
        mesh : StripMesh
            The untouched strip mesh of the (changed) design.
        curves : list of CreaseCurve
            The ordered design curves the mesh was built on (model units).
        surface : target surface, optional
            As :func:`~compas_curvefold.exact.levels.develop_exact`.
        layout : bool
            Lay the flat pattern out after a warm update (without, its
            ``flat`` is None: a caller that shows the folded model alone
            saves the layout's time).

        Returns
        -------
        ExactResult
        """
        with self._lock:
            key = (mesh.faces.shape, mesh.divisions, bool(mesh.closed))
            result = None
            if self.result is not None and key == self._key and self._moved(mesh.vertices) <= self.reach:
                result = self._warm(mesh, curves, surface, layout)
            self.warm = result is not None
            if result is None:
                result = develop_exact(mesh, curves, surface, self.settings)
                self._constraints = Constraints(mesh, result.mesh.vertices)
                self._factoriser, self._objective = Factoriser(self.settings.factorisation), None
            self.result, self._key, self._design = result, key, mesh.vertices
            return result

    def _moved(self, untouched):
        """Largest move of an untouched mesh vertex (on the design curves) from the last one, over the diagonal."""
        diagonal = float(np.linalg.norm(np.ptp(untouched, axis=0)))
        return float(np.linalg.norm(untouched - self._design, axis=1).max()) / max(diagonal, 1e-300)

    def _warm(self, mesh, curves, surface, layout):
        """SQP steps and the final projection from the last result; None when they do not end exact and sound."""
        clock = time.perf_counter()
        previous = self.result
        settings = replace(previous.settings, corner=LIVE_CORNER)
        scale = _Scale(np.concatenate([c.points for c in curves]))
        scaled = [CreaseCurve(scale(c.points, inverse=True), closed=c.closed, name=c.name) for c in curves]
        x = scale(previous.mesh.vertices, inverse=True)
        rest = scale(mesh.vertices, inverse=True)
        objective = Objective(mesh, scaled, rest, settings, surface, scale, fold_senses(mesh, x))
        if self._objective is not None and len(self._objective.terms) == len(objective.terms):
            objective.adopt(self._objective)
        self._objective = objective
        self._constraints.rescale(x)
        level = Level(mesh, rest, self._constraints, objective, settings, self._factoriser)
        log = Log(clock)
        x, mu = optimise(level, log, x, previous.damping, np.inf, self.steps)
        x, converged = polish(level, log, x, log.history["objective"][-1] if log.iterations else None)
        if not (converged and sound(level, x)):
            return None
        shape, faces, flat = scale(x), mesh.faces, None
        if layout:
            flat = lay_out_faces(shape, faces, layout_face(mesh, shape))
            flat = counter_clockwise(refine_layout(shape, faces, flat, 1), faces)
        seconds = time.perf_counter() - clock
        return ExactResult(mesh.with_vertices(shape), flat, log.history, log.iterations, True, seconds, settings, mu)


_KEPT = 16
_SOLVERS = OrderedDict()
_SOLVERS_LOCK = threading.Lock()


def live_solver(key, settings=None):
    """The process's :class:`LiveSolver` for ``key`` (a Hops endpoint, say), made on first use.

    A solver whose settings differ from ``settings`` is replaced; the
    ``_KEPT`` solvers used last are kept.

    Parameters
    ----------
    key : hashable
    settings : ExactSettings, optional

    Returns
    -------
    LiveSolver
    """
    settings = settings or ExactSettings()
    with _SOLVERS_LOCK:
        solver = _SOLVERS.pop(key, None)
        if solver is None or solver.settings != settings:
            solver = LiveSolver(settings)
        _SOLVERS[key] = solver
        while len(_SOLVERS) > _KEPT:
            _SOLVERS.popitem(last=False)
        return solver
