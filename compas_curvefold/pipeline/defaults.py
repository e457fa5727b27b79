"""What front ends show before any work is done: the solve modes, the reference case, the work budget.

This module imports only the standard library, so ``curvefold --help`` can list choices and
defaults without loading numpy, scipy or rhino3dm.
"""

from dataclasses import dataclass

MODES = ("kangaroo", "exact")
"""Solve modes :func:`~compas_curvefold.pipeline.fold.fold` offers."""
DEFAULT_MODE = "exact"
"""The mode of every front end when none is given: the CLI, :func:`fold`, the Grasshopper components, Hops."""
REFERENCE = "hypar-strong-arcs"
"""The reference case: default of ``curvefold demo`` and :func:`built_in_case`."""


@dataclass(frozen=True)
class WorkBudget:
    """The most work :func:`fold` takes on, checked before any of it starts.

    Attributes
    ----------
    max_curves : int
        Crease curves (ordering them compares every pair).
    max_divisions : int
        Segments along a crease; finer is below any fabrication tolerance and only costs memory.
    max_iterations : int
        Iterations of any one solve (kangaroo generation or unfolding, exact levels).
    max_work : float
        Mesh vertices x solver iterations, all solves together (about 2 microseconds each).
    max_memory_mb : float
        Estimated peak memory of the solve, MiB (:data:`BYTES_PER_VERTEX` per mesh vertex).
    """

    max_curves: int = 256
    max_divisions: int = 4096
    max_iterations: int = 1_000_000
    max_work: float = 1e9
    max_memory_mb: float = 2048.0
