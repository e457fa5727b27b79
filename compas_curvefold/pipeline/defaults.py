"""What front ends show before any work is done: the solve modes and the reference case.

This module imports nothing, so ``curvefold --help`` can list choices and
defaults without loading numpy, scipy or rhino3dm.
"""

MODES = ("kangaroo", "exact")
"""Solve modes :func:`~compas_curvefold.pipeline.fold.fold` offers."""
DEFAULT_MODE = "exact"
"""The mode of every front end when none is given: the CLI, :func:`fold`, the Grasshopper components, Hops."""
REFERENCE = "hypar-strong-arcs"
"""The reference case: default of ``curvefold demo`` and :func:`built_in_case`."""
