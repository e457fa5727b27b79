"""Settings and result of the exact solve."""

from dataclasses import dataclass

import numpy as np

from compas_curvefold._settings import Settings
from compas_curvefold.errors import InputError
from compas_curvefold.exact.linalg import METHODS


@dataclass
class ExactSettings(Settings):
    """Tolerances, weights and limits of the exact solve.

    Attributes
    ----------
    planarity_tol : float
        Largest face planarity accepted (relative, as ``metrics.face_planarity``).
    angle_tol : float
        Largest angle defect accepted at an interior vertex, radians; also
        the tolerance of the ring holonomy (turning in radians, closure
        relative to the design diagonal).
    optimise_tol : float
        Largest scaled constraint residual of the iterates of the SQP phase.
    objective_tol : float
        The SQP phase stops when an accepted step lowers the objective by
        less than this fraction.
    step_tol : float
        ... or moves no vertex farther than this fraction of the design diagonal.
    crease : float
        Weight of the vertices' distance to their design curves.
    slide : float
        Weight of the vertices' displacement along their curves.
    fairness : float
        Weight of the second differences of the displacement along the curves.
    surface : float
        Weight of the face centres' distance to the target surface (0: off).
    surface_vertices : bool
        The surface term measures the vertices too, not only the face
        centres (a pleat's depth: the layout refinement sets it).
    fold : float
        Weight of the fold-angle bound: a crease folding by less than
        ``fold_min`` in its sense (mountain or valley, taken from the pleated
        start) is pushed to fold further (0: off).
    fold_min : float
        Smallest fold angle of a crease, degrees.  Keeping every crease
        folded keeps the constraints regular (a crease that stops folding
        is a singular point of planarity and angle sums together).
    spacing : float
        Weight of the spacing bound: an edge along a crease shorter than
        ``spacing_min`` of its length in the untouched mesh is pushed to
        lengthen (0: off).  Vertices bunching up where they slide collapse
        quads into triangles, whose planarity is degenerate.
    spacing_min : float
        Smallest length of a crease edge, as a fraction of its untouched length.
    spacing_rulings : bool
        The spacing bound holds for the rulings too (the layout refinement
        sets it).
    width_min : float
        Smallest width of a strip across it, each corner of a quad to the
        line of the opposite crease edge, as a fraction of the same distance
        in the untouched mesh; with weight ``spacing`` (0: no bound, the
        default, which the layout refinement keeps: a bound keeps its
        strips from tapering into wedges at the price of deeper folds,
        ``exact/refine.py``).
    corner : float
        Weight of the corner bound: a quad corner whose sine falls under
        ``corner_min`` is pushed back (0: off, the default of a cold solve;
        the warm updates of :class:`~compas_curvefold.exact.interactive.LiveSolver`
        turn it on).
    corner_min : float
        Smallest sine of a quad corner the corner bound lets be, above ``convexity``.
    fold_starts : tuple of float
        Strip tilts, degrees, of the deep pleated starts (each in both
        mountain/valley phases) tried on the coarsest level when the solve
        from the plain and the ``pleat`` starts comes back unfolded (an
        interior crease's median fold under ``folded_below``) or reaches
        no exact state; empty: never.
        A deep pleat keeps the fold: the minimum-norm projection from a
        shallow one lands on the flat sheet.
    homotopy : int
        Steps of the projection from a deep pleated start along
        ``c(x) - t c(x_start)``, ``t`` from 1 to 0 (a bare projection from
        such a start stalls on rings).
    homotopy_retry : int
        Steps of a second homotopy when the first one's best result is not
        sound (a collapsed quad: the circular-pleat hypar).
    folded_surface : float
        Weight of the target surface in the objective of a solve from a deep
        pleated start (the pleated sheet should zigzag about the target).
    folded_fold_min : float
        ``fold_min`` of a solve from a deep pleated start, degrees.
    folded_gain : float
        An unfolded result whose vertices follow their design curves this many
        times closer than a flat sheet on the design's best-fit plane (a
        developable target) is kept without trying deep pleats.
    folded_objective_tol : float
        ``objective_tol`` of a solve from a deep pleated start (its SQP deepens
        the folds towards the design and the target in many small steps).
    folded_below : float
        A crease whose median fold is smaller, degrees, counts as unfolded.
    fold_max : float
        Largest fold of a sound result, degrees (with convex quads).
    pleat : float
        Tilt of the strips, degrees, of a second, pleated start (0: only the
        start as given); the solve keeps whichever start ends closer to the design.
    convexity : float
        Smallest sine of a corner angle accepted in a quad (keeps rulings
        from crossing and quads from folding over).
    damping : float
        Initial Levenberg-Marquardt ``mu`` of the SQP phase.
    regularisation : float
        ``delta`` of the KKT system's constraint block (raised a thousandfold
        whenever a factorisation is singular).  Too small a value lets
        dependent constraints (a crease that stops folding) blow the
        multipliers up and round-off spoil the step.
    max_iterations : int
        Safety limit on the steps of each phase; reaching it in the final
        projection means the solve did not converge.
    factorisation : str
        Factorisation of the KKT and projection systems: ``"qdldl"`` (LDL^T
        with one symbolic analysis per sparsity pattern; SuperLU when the
        ``qdldl`` package does not import) or ``"superlu"`` (a sparse LU
        from scratch every step).
    coarsest : int
        Divisions of the coarsest level of the solve (see :func:`division_levels`);
        at least the mesh's divisions: one level.
    """

    planarity_tol: float = 1e-10
    angle_tol: float = 1e-10
    optimise_tol: float = 1e-6
    objective_tol: float = 1e-3
    step_tol: float = 1e-9
    crease: float = 1.0
    slide: float = 0.1
    fairness: float = 1e-2
    surface: float = 0.0
    surface_vertices: bool = False
    fold: float = 1.0
    fold_min: float = 3.0
    spacing: float = 1.0
    spacing_min: float = 0.25
    spacing_rulings: bool = False
    width_min: float = 0.0
    corner: float = 0.0
    corner_min: float = 0.06
    pleat: float = 12.0
    fold_starts: tuple = (20.0, 30.0, 40.0)
    homotopy: int = 20
    homotopy_retry: int = 80
    folded_surface: float = 1.0
    folded_fold_min: float = 5.0
    folded_objective_tol: float = 1e-5
    folded_gain: float = 10.0
    folded_below: float = 2.0
    fold_max: float = 120.0
    convexity: float = 0.05
    damping: float = 1.0
    regularisation: float = 1e-12
    max_iterations: int = 300
    coarsest: int = 16
    factorisation: str = "qdldl"

    def check(self):
        """Raise InputError on settings no solve can use."""
        self.require(
            ("planarity_tol", "angle_tol", "optimise_tol", "objective_tol", "step_tol", "crease", "damping"),
            strict=True,
        )
        self.require(("slide", "fairness", "surface", "fold", "spacing", "corner", "regularisation"))
        if not 0.0 <= self.fold_min < 90.0:
            raise InputError(f"fold_min is {self.fold_min} degrees; give an angle from 0 to 90 degrees")
        if not 0.0 <= self.spacing_min < 1.0:
            raise InputError(f"spacing_min is {self.spacing_min}; give a fraction from 0 to 1")
        if not 0.0 <= self.width_min < 1.0:
            raise InputError(f"width_min is {self.width_min}; give a fraction from 0 to 1")
        if not 0.0 <= self.pleat < 60.0:
            raise InputError(f"pleat is {self.pleat} degrees; give a strip tilt from 0 to 60 degrees")
        if not all(0.0 < tilt < 60.0 for tilt in self.fold_starts):
            raise InputError(f"fold_starts are {self.fold_starts} degrees; give strip tilts from 0 to 60 degrees")
        self.require_count("homotopy", 1, "steps")
        if not 0.0 <= self.folded_fold_min < 90.0 or not 0.0 < self.fold_max <= 180.0:
            raise InputError("folded_fold_min and fold_max are angles; give 0-90 and 0-180 degrees")
        if not 0.0 <= self.convexity < 1.0:
            raise InputError(f"convexity is {self.convexity}; give a sine from 0 to 1")
        if not 0.0 <= self.corner_min < 1.0:
            raise InputError(f"corner_min is {self.corner_min}; give a sine from 0 to 1")
        self.require_count("coarsest", 3, "divisions")
        self.require_count("max_iterations", 1, "")
        if self.factorisation not in METHODS:
            raise InputError(f"factorisation is {self.factorisation!r}; give one of {', '.join(METHODS)}")


@dataclass
class ExactResult:
    """The developable folded mesh, its flat pattern and how the solve went.

    Attributes
    ----------
    mesh : StripMesh
        Same topology as the input, developable vertex positions (model units).
    flat : (n, 2) float or None
        The flat pattern laid out face by face, faces counter-clockwise
        (None from a warm update asked for no layout, ``LiveSolver.update``).
    history : dict of str -> list of float
        Per accepted step: ``start`` (0 the start as given, 1 the pleated
        start), ``iteration``, ``phase`` (0 projection, 1 SQP, 2 final
        projection; the final projection follows the better start), ``constraint_max`` (largest scaled constraint),
        ``planarity_max``, ``angle_defect_max``, ``holonomy_max`` (read
        off the constraint rows; on the last row measured as
        :mod:`compas_curvefold.metrics` does),
        ``objective``, ``step`` (largest vertex move / diagonal), ``damping``
        and ``seconds`` since the start.
    iterations : int
        Accepted steps of all phases.
    converged : bool
        Every tolerance was met.
    seconds : float
    settings : ExactSettings, optional
        The settings the finest level was solved with (those of a deep
        pleated start's solve when one was kept).
    damping : float, optional
        The SQP damping ``mu`` the finest level ended with.
    """

    mesh: object
    flat: np.ndarray
    history: dict
    iterations: int
    converged: bool
    seconds: float
    settings: object = None
    damping: float = None
