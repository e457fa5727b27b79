"""The phases of the exact solve on one level: projection, SQP, final projection, as functions.

Their state is explicit: a :class:`Level` (the strip mesh, its constraints and
objective, the settings it is solved with) and a :class:`Log` (the history of
accepted steps); positions ``x`` are ``(n, 3)`` scaled floats.
"""

import time
from dataclasses import dataclass
from dataclasses import field
from dataclasses import replace

import numpy as np

from compas_curvefold.exact.constraints import Homotopy
from compas_curvefold.exact.constraints import corner_sines
from compas_curvefold.exact.linalg import _STABLE_DAMPING
from compas_curvefold.exact.linalg import Factoriser
from compas_curvefold.exact.linalg import KKTSystem
from compas_curvefold.exact.linalg import projection_step
from compas_curvefold.mesh.topology import boundary_vertices
from compas_curvefold.mesh.topology import crease_edges
from compas_curvefold.mesh.topology import crease_hinges
from compas_curvefold.metrics.measures import angle_defects
from compas_curvefold.metrics.measures import dihedral_angles
from compas_curvefold.metrics.measures import face_planarity

_TINY = 1e-300


# Smallest damping of the final projection's A A^T: its steps are Gauss-Newton to round-off.
_POLISH_DAMPING = 1e-18


# The final projection goes on while its residual falls, down to this.
_ROUND_OFF = 1e-15


# Accepted projection steps that must halve the residual between them, or the projection gives up.
_STALL = 10


# A homotopy step's projection: its tolerance and its largest number of tries (the last step, to the exact
# constraints, gets the settings' ``max_iterations``).
_HOMOTOPY_TOL = 1e-8
_HOMOTOPY_STEPS = 50


# Second-order corrections of an SQP step (with its own factorisation) before projection steps take over.
_CORRECTIONS = 4


@dataclass(frozen=True)
class Level:
    """One level of the solve: its strip mesh, constraints, objective and the settings it is solved with.

    Attributes
    ----------
    mesh : StripMesh
    rest : (n, 3) float
        Scaled untouched positions.
    constraints : Constraints or Homotopy
    objective : Objective
    settings : ExactSettings
    factoriser : Factoriser, optional
        Keeps the symbolic analyses of the level's linear systems (default:
        a new one with ``settings.factorisation``).
    """

    mesh: object
    rest: np.ndarray
    constraints: object
    objective: object
    settings: object
    factoriser: object = None
    faces: np.ndarray = field(init=False)
    hinges: np.ndarray = field(init=False)
    hinge_curve: np.ndarray = field(init=False)
    interior: int = field(init=False)

    def __post_init__(self):
        """Derive the faces and the crease hinges (with their curves) from the mesh."""
        if self.factoriser is None:
            object.__setattr__(self, "factoriser", Factoriser(self.settings.factorisation))
        object.__setattr__(self, "faces", np.asarray(self.mesh.faces))
        object.__setattr__(self, "hinges", crease_hinges(self.mesh))
        object.__setattr__(self, "hinge_curve", np.asarray(self.mesh.edge_curve)[crease_edges(self.mesh)])
        object.__setattr__(self, "interior", int(np.count_nonzero(~boundary_vertices(self.faces, len(self.rest)))))

    @property
    def divisions(self):
        """Segments along every curve of the level's mesh."""
        return self.mesh.divisions


@dataclass
class Log:
    """The history of the accepted steps of a solve (every level, every start) and their count."""

    clock: float
    iterations: int = 0
    start: int = 0
    history: dict = field(default_factory=lambda: {key: [] for key in Log.KEYS})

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

    def record(self, level, phase, x, c, f, step, mu, full=False):
        """Append one history row; returns its feasibility figures (:func:`figures`, ``full`` as there)."""
        measured = figures(level, x, c, full)
        row = (level.divisions, self.start, self.iterations, phase, np.abs(c).max(initial=0.0), *measured, f, step, mu)
        for key, value in zip(self.KEYS, row + (time.perf_counter() - self.clock,)):
            self.history[key].append(float(value))
        return measured


def figures(level, x, c, full=True):
    """Planarity max, angle-defect max and holonomy residual max at x, whose constraint residuals are c.

    With ``full`` planarity and angle defects are measured as
    :mod:`compas_curvefold.metrics` does (an SVD per face); without, they
    are read off the constraint rows: the quads' relative distance between
    their diagonals (at most twice the metrics' planarity on convex quads,
    and at least it, where the quads' scales were last fixed) and the
    angle-sum residuals (the metrics' angle defects, to round-off).
    """
    f = len(level.faces)
    holonomy = float(np.abs(c[-3:]).max()) if level.constraints.ring is not None else 0.0
    if not full:
        return np.abs(c[:f]).max(initial=0.0), np.abs(c[f : f + level.interior]).max(initial=0.0), holonomy
    planarity = float(face_planarity(x, level.faces).max())
    defects = angle_defects(x, level.faces)
    defect = float(np.nanmax(defects)) if np.any(~np.isnan(defects)) else 0.0
    return planarity, defect, holonomy


def feasible(level, measured):
    """The figures meet the planarity and angle tolerances."""
    planarity, defect, holonomy = measured
    return planarity <= level.settings.planarity_tol and max(defect, holonomy) <= level.settings.angle_tol


def value(level, x):
    """Half the squared objective at x."""
    r = level.objective(x, jacobian=False)
    return 0.5 * float(r @ r)


def convex(level, x):
    """Every quad convex by more than the convexity limit (rulings do not cross)."""
    return bool(corner_sines(x, level.faces).min() > level.settings.convexity)


def sound(level, x):
    """Every quad convex (rulings do not cross) and no crease folded past ``fold_max`` degrees."""
    if not convex(level, x):
        return False
    angle, _ = dihedral_angles(x, *level.hinges)
    return bool(np.degrees(np.abs(angle)).max(initial=0.0) < level.settings.fold_max)


def feasible_at(level, x):
    """The constraints hold at x to ``optimise_tol``."""
    return bool(np.abs(level.constraints(x, jacobian=False)).max(initial=0.0) <= level.settings.optimise_tol)


def folded(level, x):
    """Every interior crease's median fold is at least ``folded_below`` degrees."""
    angle, _ = dihedral_angles(x, *level.hinges)
    curve = level.hinge_curve
    medians = [np.median(np.abs(angle[curve == i])) for i in np.unique(curve)]
    return bool(np.degrees(min(medians, default=np.inf)) >= level.settings.folded_below)


def project(level, log, x, tol, limit, phase=None):
    """Levenberg-Marquardt on the constraints until max |c| <= tol (or ``limit`` tries).

    It also stops when ``_STALL`` accepted steps in a row have not
    halved the residual: such a start is stuck far from the constraints.
    Returns the positions and their largest scaled residual; records
    every accepted step when ``phase`` is given.
    """
    c, A = level.constraints(x)
    damping = 1e-12
    tries = 0
    norms = [np.linalg.norm(c)]
    while np.abs(c).max(initial=0.0) > tol and tries < limit:
        if len(norms) > _STALL and norms[-1] > 0.5 * norms[-1 - _STALL]:
            break
        tries += 1
        dx = projection_step(A, c, damping, factoriser=level.factoriser).reshape(-1, 3)
        trial = x + dx
        c_trial = level.constraints(trial, jacobian=False)
        if not np.linalg.norm(c_trial) < np.linalg.norm(c):
            damping *= 10.0
            continue
        x, damping = trial, max(damping / 10.0, 1e-15)
        c, A = level.constraints(x)
        norms.append(np.linalg.norm(c))
        if phase is not None:
            log.iterations += 1
            log.record(level, phase, x, c, value(level, x), float(np.linalg.norm(dx, axis=1).max()), damping)
    return x, float(np.abs(c).max(initial=0.0))


def corrected(level, log, x, correct, bound):
    """Positions brought back onto the constraints: second-order corrections, then projection steps if need be.

    Returns the positions and their largest scaled residual (infinite,
    without projection steps, when the corrections stall at an objective
    of ``bound`` or more: the step would be rejected anyway).
    """
    tol = level.settings.optimise_tol
    c = level.constraints(x, jacobian=False)
    for _ in range(_CORRECTIONS):
        if np.abs(c).max(initial=0.0) <= tol:
            return x, float(np.abs(c).max(initial=0.0))
        trial = x + correct(c).reshape(-1, 3)
        with np.errstate(over="ignore", invalid="ignore"):  # a diverging correction: rejected below
            c_trial = level.constraints(trial, jacobian=False)
            shrank = np.linalg.norm(c_trial) < 0.5 * np.linalg.norm(c)
        if not shrank:
            break
        x, c = trial, c_trial
    if value(level, x) >= bound:
        return x, np.inf
    return project(level, log, x, tol, 8)


def optimise(level, log, x, mu, patience, limit=None, skip_negligible=False):
    """SQP steps from a point that meets the constraints to ``optimise_tol``.

    Starts with damping ``mu`` and gives up after ``patience`` rejected
    steps in a row (or when ``mu`` passes 1e10), or after ``limit`` tries
    (default ``settings.max_iterations``); returns the positions and the
    last damping.  With ``skip_negligible`` it takes no step where
    :func:`negligible` holds at the start.
    """
    s = level.settings
    r, J = level.objective(x)
    if skip_negligible and negligible(J, r, mu, s.objective_tol):
        return x, mu
    c, A = level.constraints(x)
    system = KKTSystem(J, r, A, c, s.regularisation, level.factoriser)
    f = 0.5 * float(r @ r)
    rejected = 0
    for _ in range(int(s.max_iterations if limit is None else limit)):
        dx, predicted, correct = system.step(mu)
        trial, residual = corrected(level, log, x + dx.reshape(-1, 3), correct, f)
        r_trial, J_trial = level.objective(trial) if residual <= s.optimise_tol else (None, None)
        f_trial = 0.5 * float(r_trial @ r_trial) if r_trial is not None else np.inf
        if not (f_trial < f and convex(level, trial)):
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
        x, r, J, f = trial, r_trial, J_trial, f_trial
        c, A = level.constraints(x)
        system = KKTSystem(J, r, A, c, s.regularisation, level.factoriser)
        log.iterations += 1
        log.record(level, 1, x, c, f, step, mu)
        if decrease <= s.objective_tol or step <= s.step_tol:
            return x, mu
    return x, mu


def negligible(J, r, mu, objective_tol):
    """No SQP step with damping ``mu`` could lower the objective ``r . r / 2`` by ``objective_tol`` of itself.

    The step of least ``|r + J dx|^2 / 2 + mu |dx|^2 / 2`` within the
    linearised constraints lowers that model by at most ``|J^T r|^2 / (2 mu)``.
    A refined level starts near its optimum with the damping the level below
    ended with; where this bound holds, its SQP would take one step that
    ends it (or none), at the cost of a factorisation of the level's size.
    """
    gradient = J.T @ r
    return float(gradient @ gradient) <= mu * objective_tol * float(r @ r)


def polish(level, log, x, objective=None):
    """Gauss-Newton on the constraints alone until the tolerances hold and the residual stops falling.

    Going on to round-off once the tolerances hold costs a step or two
    (the convergence is quadratic) and keeps the flat layout's edge-length
    drift at round-off too; where the constraints are nearly dependent (a
    crease whose fold angle passes through zero) the convergence is
    linear, and once the tolerances hold the projection stops after
    ``_STALL`` steps in a row that do not halve the residual.  A step that
    does not lower the residual is retried once by iterative refinement on
    a factorisation with a stable damping (large meshes, whose
    factorisation at the smallest damping loses its accuracy), then with a
    hundredfold damping (Levenberg-Marquardt).  Its steps move the
    positions by round-off of the objective, which is evaluated once, where
    the projection ends, for all its history rows.  The steps judge the
    tolerances on the figures read off the constraint rows (the quads'
    scales fixed where the projection starts make the planarity rows bound
    the metrics' planarity from above); where it ends they are measured
    as the metrics do, for the result and the last history row.  Returns
    the positions and whether every tolerance holds.  ``objective`` is the
    objective at x when the caller knows it (it then stands for the
    objective where the projection ends).
    """
    s = level.settings
    level.constraints.rescale(x)
    c, A = level.constraints(x)
    measured = figures(level, x, c, full=False)
    damping = _POLISH_DAMPING
    refine = False
    slow = 0
    first = len(log.history["objective"])
    for _ in range(int(s.max_iterations)):
        if feasible(level, measured) and np.abs(c).max() <= _ROUND_OFF:
            break  # the test below would stop here too, after a step it would throw away
        dx = projection_step(A, c, damping, refine, level.factoriser).reshape(-1, 3)
        trial = x + dx
        c_trial = level.constraints(trial, jacobian=False)
        falling = bool(np.linalg.norm(c_trial) < np.linalg.norm(c))
        slow = slow + 1 if np.linalg.norm(c_trial) > 0.5 * np.linalg.norm(c) else 0
        if feasible(level, measured) and (np.abs(c).max() <= _ROUND_OFF or not falling or slow > _STALL):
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
        x, (c, A) = trial, level.constraints(trial)
        log.iterations += 1
        step = float(np.linalg.norm(dx, axis=1).max())
        measured = log.record(level, 2, x, c, np.nan, step, damping)
    measured = figures(level, x, c)
    if len(log.history["objective"]) > first:
        f = value(level, x) if objective is None else objective
        log.history["objective"][first:] = [f] * (len(log.history["objective"]) - first)
        for key, figure in zip(("planarity_max", "angle_defect_max", "holonomy_max"), measured):
            log.history[key][-1] = figure
    return x, feasible(level, measured)


def follow_homotopy(level, x, steps):
    """Project along ``c(x) - t c(x_start)`` while ``t`` falls from 1 to 0 in ``steps`` steps (nothing recorded)."""
    shifted = replace(level, constraints=Homotopy(level.constraints, x))
    for t in np.linspace(1.0, 0.0, int(steps) + 1)[1:]:
        shifted.constraints.t = t
        limit = _HOMOTOPY_STEPS if t > 0 else int(level.settings.max_iterations)
        x, _ = project(shifted, None, x, _HOMOTOPY_TOL, limit)
    return x


def best_of(runs, log, mu, patience=np.inf, homotopy=0):
    """Projection (along a homotopy of ``homotopy`` steps, if any) and SQP (unless :func:`negligible`) from every start.

    Parameters
    ----------
    runs : list of (x, Level)
        Scaled start positions and the level to solve from them (each start
        has its own fold senses).
    log : Log
    mu : float
        Initial damping of the SQP.
    patience : float
        Rejected SQP steps in a row before it stops.
    homotopy : int
        Steps of :func:`follow_homotopy` before the projection (0: none).

    Returns
    -------
    x : (n, 3) float
        The sound result (convex quads, folds under ``fold_max``) that ends
        closest to the design, or the closest of all when none is sound.
    mu : float
        The damping its SQP ended with.
    level : Level
        The level of the winning start.
    """
    best, best_value, best_run, best_mu = None, (True, np.inf, np.inf), 0, mu
    for index, (x, level) in enumerate(runs):
        s = level.settings
        log.start = index
        c = level.constraints(x, jacobian=False)
        log.record(level, 0, x, c, value(level, x), 0.0, 0.0)
        if homotopy:
            x = follow_homotopy(level, x, homotopy)
        x, residual = project(level, log, x, s.optimise_tol, int(s.max_iterations), phase=0)
        ended = mu
        if residual <= s.optimise_tol:
            x, ended = optimise(level, log, x, mu, patience, skip_negligible=True)
        met = residual <= s.optimise_tol
        objective = value(level, x) if met else np.inf
        key = (not (met and sound(level, x)), objective, residual)
        if best is None or key < best_value:
            best, best_value, best_run, best_mu = x, key, index, ended
    log.start = best_run
    return best, best_mu, runs[best_run][1]
