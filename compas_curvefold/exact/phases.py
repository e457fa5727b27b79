"""The phases of the exact solve on one level: projection, SQP, final projection."""

import time

import numpy as np

from compas_curvefold.exact.constraints import Homotopy
from compas_curvefold.exact.constraints import corner_sines
from compas_curvefold.exact.linalg import _STABLE_DAMPING
from compas_curvefold.exact.linalg import kkt_step
from compas_curvefold.exact.linalg import projection_step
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


class _Solver:
    """The three phases of :func:`develop_exact` on scaled positions, with their history."""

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

    def __init__(self, settings, clock):
        self.settings = settings
        self.clock = clock
        self.iterations = 0
        self.start = 0
        self.history = {key: [] for key in self.KEYS}

    def use(self, problem):
        """Solve the given level from now on."""
        self.problem = problem
        self.faces = np.asarray(problem.mesh.faces)
        self.hinges = crease_hinges(problem.mesh)
        self.hinge_curve = np.asarray(problem.mesh.edge_curve)[crease_edges(problem.mesh)]
        self.constraints = problem.constraints
        self.objective = problem.objective
        self.divisions = problem.divisions

    def figures(self, x, c):
        """Planarity max, angle-defect max (metrics definitions) and holonomy residual max."""
        planarity = float(face_planarity(x, self.faces).max())
        defects = angle_defects(x, self.faces)
        defect = float(np.nanmax(defects)) if np.any(~np.isnan(defects)) else 0.0
        holonomy = float(np.abs(c[-3:]).max()) if self.constraints.ring is not None else 0.0
        return planarity, defect, holonomy

    def feasible(self, figures):
        planarity, defect, holonomy = figures
        return planarity <= self.settings.planarity_tol and max(defect, holonomy) <= self.settings.angle_tol

    def record(self, phase, x, c, f, step, mu):
        """Append one history row; returns the feasibility figures."""
        figures = self.figures(x, c)
        row = (self.divisions, self.start, self.iterations, phase, np.abs(c).max(initial=0.0), *figures, f, step, mu)
        for key, value in zip(self.KEYS, row + (time.perf_counter() - self.clock,)):
            self.history[key].append(float(value))
        return figures

    def value(self, x):
        r = self.objective(x, jacobian=False)
        return 0.5 * float(r @ r)

    def convex(self, x):
        return bool(corner_sines(x, self.faces).min() > self.settings.convexity)

    def project(self, x, tol, limit, phase=None):
        """Levenberg-Marquardt on the constraints until max |c| <= tol (or ``limit`` tries).

        It also stops when ``_STALL`` accepted steps in a row have not
        halved the residual: such a start is stuck far from the constraints.
        Returns the positions and their largest scaled residual; records
        every accepted step when ``phase`` is given.
        """
        c, A = self.constraints(x)
        damping = 1e-12
        tries = 0
        norms = [np.linalg.norm(c)]
        while np.abs(c).max(initial=0.0) > tol and tries < limit:
            if len(norms) > _STALL and norms[-1] > 0.5 * norms[-1 - _STALL]:
                break
            tries += 1
            dx = projection_step(A, c, damping).reshape(-1, 3)
            trial = x + dx
            c_trial = self.constraints(trial, jacobian=False)
            if not np.linalg.norm(c_trial) < np.linalg.norm(c):
                damping *= 10.0
                continue
            x, damping = trial, max(damping / 10.0, 1e-15)
            c, A = self.constraints(x)
            norms.append(np.linalg.norm(c))
            if phase is not None:
                self.iterations += 1
                self.record(phase, x, c, self.value(x), float(np.linalg.norm(dx, axis=1).max()), damping)
        return x, float(np.abs(c).max(initial=0.0))

    def corrected(self, x, correct, bound):
        """Positions brought back onto the constraints: second-order corrections, then projection steps if need be.

        Returns the positions and their largest scaled residual (infinite,
        without projection steps, when the corrections stall at an objective
        of ``bound`` or more: the step would be rejected anyway).
        """
        tol = self.settings.optimise_tol
        c = self.constraints(x, jacobian=False)
        for _ in range(_CORRECTIONS):
            if np.abs(c).max(initial=0.0) <= tol:
                return x, float(np.abs(c).max(initial=0.0))
            trial = x + correct(c).reshape(-1, 3)
            c_trial = self.constraints(trial, jacobian=False)
            if not np.linalg.norm(c_trial) < 0.5 * np.linalg.norm(c):
                break
            x, c = trial, c_trial
        if self.value(x) >= bound:
            return x, np.inf
        return self.project(x, tol, 8)

    def optimise(self, x, mu, patience):
        """SQP steps from a point that meets the constraints to ``optimise_tol``.

        Starts with damping ``mu`` and gives up after ``patience`` rejected
        steps in a row (or when ``mu`` passes 1e10); returns the positions
        and the last damping.
        """
        s = self.settings
        r, J = self.objective(x)
        c, A = self.constraints(x)
        f = 0.5 * float(r @ r)
        rejected = 0
        for _ in range(int(s.max_iterations)):
            dx, predicted, correct = kkt_step(J, r, A, c, mu, s.regularisation)
            trial, residual = self.corrected(x + dx.reshape(-1, 3), correct, f)
            f_trial = self.value(trial) if residual <= s.optimise_tol else np.inf
            if not (f_trial < f and self.convex(trial)):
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
            x = trial
            r, J = self.objective(x)
            c, A = self.constraints(x)
            f = 0.5 * float(r @ r)
            self.iterations += 1
            self.record(1, x, c, f, step, mu)
            if decrease <= s.objective_tol or step <= s.step_tol:
                return x, mu
        return x, mu

    def polish(self, x):
        """Gauss-Newton on the constraints alone until the tolerances hold and the residual stops falling.

        Going on to round-off once the tolerances hold costs a step or two
        (the convergence is quadratic) and keeps the face-by-face layout's
        edge-length drift at round-off too; where the constraints are
        nearly dependent (a crease whose fold angle passes through zero) the
        convergence is linear, and once the tolerances hold the projection
        stops after ``_STALL`` steps in a row that do not halve the residual.  A step that does not lower the
        residual is retried once by iterative refinement on a factorisation
        with a stable damping (large meshes, whose factorisation at the
        smallest damping loses its accuracy), then with a hundredfold
        damping (Levenberg-Marquardt).
        """
        s = self.settings
        self.constraints.rescale(x)
        c, A = self.constraints(x)
        figures = self.figures(x, c)
        damping = _POLISH_DAMPING
        refine = False
        slow = 0
        for _ in range(int(s.max_iterations)):
            dx = projection_step(A, c, damping, refine).reshape(-1, 3)
            trial = x + dx
            c_trial, A_trial = self.constraints(trial)
            falling = bool(np.linalg.norm(c_trial) < np.linalg.norm(c))
            slow = slow + 1 if np.linalg.norm(c_trial) > 0.5 * np.linalg.norm(c) else 0
            if self.feasible(figures) and (np.abs(c).max() <= _ROUND_OFF or not falling or slow > _STALL):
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
            x, c, A = trial, c_trial, A_trial
            self.iterations += 1
            figures = self.record(2, x, c, self.value(x), float(np.linalg.norm(dx, axis=1).max()), damping)
        return x, self.feasible(figures)

    def sound(self, x):
        """Every quad convex (rulings do not cross) and no crease folded past ``fold_max`` degrees."""
        if not self.convex(x):
            return False
        angle, _ = dihedral_angles(x, *self.hinges)
        return bool(np.degrees(np.abs(angle)).max(initial=0.0) < self.settings.fold_max)

    def feasible_at(self, x):
        """The constraints hold at x to ``optimise_tol``."""
        return bool(np.abs(self.constraints(x, jacobian=False)).max(initial=0.0) <= self.settings.optimise_tol)

    def folded(self, x):
        """Every interior crease's median fold is at least ``folded_below`` degrees."""
        angle, _ = dihedral_angles(x, *self.hinges)
        curve = self.hinge_curve
        medians = [np.median(np.abs(angle[curve == i])) for i in np.unique(curve)]
        return bool(np.degrees(min(medians, default=np.inf)) >= self.settings.folded_below)

    def follow_homotopy(self, x, steps):
        """Project along ``c(x) - t c(x_start)`` while ``t`` falls from 1 to 0 in ``steps`` steps."""
        exact = self.constraints
        self.constraints = Homotopy(exact, x)
        try:
            for t in np.linspace(1.0, 0.0, int(steps) + 1)[1:]:
                self.constraints.t = t
                x, _ = self.project(x, _HOMOTOPY_TOL, _HOMOTOPY_STEPS if t > 0 else int(self.settings.max_iterations))
        finally:
            self.constraints = exact
        return x

    def best_of(self, runs, mu, patience=np.inf, homotopy=0):
        """Projection (along a homotopy of ``homotopy`` steps, if any) and SQP from every start.

        Parameters
        ----------
        runs : list of (x, problem)
            Scaled start positions and the level problem to solve from them
            (each start has its own fold senses).
        mu : float
            Initial damping of the SQP.
        patience : float
            Rejected SQP steps in a row before it stops.
        homotopy : int
            Steps of :meth:`follow_homotopy` before the projection (0: none).

        Returns
        -------
        x : (n, 3) float
            The sound result (convex quads, folds under ``fold_max``) that ends
            closest to the design, or the closest of all when none is sound.
        mu : float
            The damping its SQP ended with.
        """
        s = self.settings
        best, best_value, best_run, best_mu = None, (True, np.inf, np.inf), 0, mu
        for index, (x, problem) in enumerate(runs):
            self.start = index
            self.use(problem)
            c = self.constraints(x, jacobian=False)
            self.record(0, x, c, self.value(x), 0.0, 0.0)
            if homotopy:
                x = self.follow_homotopy(x, homotopy)
            x, residual = self.project(x, s.optimise_tol, int(s.max_iterations), phase=0)
            ended = mu
            if residual <= s.optimise_tol:
                x, ended = self.optimise(x, mu, patience)
            feasible = residual <= s.optimise_tol
            value = self.value(x) if feasible and self.convex(x) else np.inf
            key = (not (feasible and self.sound(x)), value, residual)
            if best is None or key < best_value:
                best, best_value, best_run, best_mu = x, key, index, ended
        self.start = best_run
        self.use(runs[best_run][1])
        return best, best_mu
