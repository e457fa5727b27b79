"""Built-in cases: target surfaces with crease patterns, shipped as .3dm files in ``data/``.

The reference case of the paper's §4 is a hyperbolic paraboloid with a
curved-crease pattern: :data:`REFERENCE`, the straight-edged hypar with six
concentric arcs.  Each case is a target surface (``surfaces``) and a 2D
pattern (``pattern``) flowed onto it; :func:`write_case_3dm` stores it as a
Rhino file (surface on layer ``surface``, creases as degree-3 NURBS on layer
``creases``), and :func:`built_in_case` reads the shipped file back through
the same reader as ``curvefold run``.

The Kangaroo mirror holds the creases on the target surface, so its strips
hug the surface and the folded mesh keeps the surface's total Gaussian
curvature as angle defect (Gauss-Bonnet); flattening then has to stretch
edges by roughly |K| r^2 / 8 over a sheet of radius r.  The built-in
surfaces are curved so that this stays within the 3 % drift limit.

Exact mode makes the strips developable and moves the creases instead.
At a folded curved crease the two strips' tangent planes are mirror images
in the crease's osculating plane, so its normal curvature and its curvature
within the sheet satisfy ``tan(fold / 2) = |k_n| / k_g``: a crease can follow
a target that bends it only where it also curves within the sheet.  Arcs
fold exactly close to their design curves; waves, whose in-sheet curvature
vanishes at their inflections, must straighten out of the surface there:
on ``hypar-waves`` they move 5 % of the diagonal, which its crease report
states.
"""

import os
from dataclasses import dataclass
from typing import Callable

from compas_curvefold.errors import InputError
from compas_curvefold.geometry import pattern as patterns
from compas_curvefold.geometry import surfaces
from compas_curvefold.pipeline.defaults import REFERENCE

DATA = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "data")
"""The folder of the built-in case files, ``compas_curvefold/data`` (in a source tree a link to ``data/``)."""


CURVE_POINTS = 129
"""Interpolation points per crease when a case is written as NURBS curves."""


@dataclass
class Case:
    """A built-in case.

    Attributes
    ----------
    description : str
    surface : callable
        () -> target surface.
    pattern : callable
        () -> CreasePattern.
    filename : str
        The .3dm file in ``data/``.
    """

    description: str
    surface: Callable
    pattern: Callable
    filename: str


CASES = {
    "hypar-arcs": Case(
        "hyperbolic paraboloid with straight edges, 6 concentric arcs (the reference case)",
        lambda: surfaces.HyparSurface(size=1.0, height=0.1, form="corners"),
        lambda: patterns.concentric_arcs(count=6),
        "hypar_arcs.3dm",
    ),
    "hypar-waves": Case(
        "hyperbolic paraboloid, 7 parallel wavy creases (waves cannot fold exactly on it)",
        lambda: surfaces.HyparSurface(size=1.0, height=0.1, form="saddle"),
        lambda: patterns.parallel_waves(count=7, amplitude=0.02),
        "hypar_waves.3dm",
    ),
    "hypar-rings": Case(
        "hyperbolic paraboloid, 6 concentric rings around a central hole",
        lambda: surfaces.HyparSurface(size=1.0, height=0.1, form="saddle"),
        lambda: patterns.concentric_rings(count=6, hole=0.3),
        "hypar_rings.3dm",
    ),
    "saddle-waves": Case(
        "freeform saddle (K < 0), 7 wavy creases",
        lambda: surfaces.saddle(size=1.0, height=0.08),
        lambda: patterns.parallel_waves(count=7, amplitude=0.02),
        "saddle_waves.3dm",
    ),
    "bump-rings": Case(
        "dome (K > 0), 6 elliptic rings around a hole",
        lambda: surfaces.bump(size=1.0, height=0.08),
        lambda: patterns.concentric_rings(count=6, hole=0.3, rectangle=(0.0, 0.1, 1.0, 0.9)),
        "bump_rings.3dm",
    ),
    "bump-arcs": Case(
        "dome (K > 0), 6 open arcs",
        lambda: surfaces.bump(size=1.0, height=0.08),
        lambda: patterns.concentric_arcs(count=6),
        "bump_arcs.3dm",
    ),
    "saddle-bump-arcs": Case(
        "freeform with K < 0 and K > 0 regions, 6 arcs",
        lambda: surfaces.saddle_bump(size=1.0, height=0.06),
        lambda: patterns.concentric_arcs(count=6),
        "saddle_bump_arcs.3dm",
    ),
    "cylinder-waves": Case(
        "cylinder (developable), 7 wavy creases around it",
        lambda: surfaces.cylinder(size=1.0, radius=0.8),
        lambda: patterns.parallel_waves(count=7, amplitude=0.02),
        "cylinder_waves.3dm",
    ),
}


def case_model(name):
    """The model of a built-in case made directly from its surface and pattern (no file)."""
    from compas_curvefold.pipeline.model import model_from_pattern

    case = _case(name)
    return model_from_pattern(case.surface(), case.pattern(), name=name)


def _case(name):
    if name not in CASES:
        raise InputError(f"unknown case {name!r}; use one of {', '.join(CASES)}")
    return CASES[name]


def case_path(name):
    """Path of a built-in case's shipped .3dm file."""
    return os.path.join(DATA, _case(name).filename)


def built_in_case(name=REFERENCE):
    """The model of a built-in case, read from its shipped .3dm file like ``curvefold run`` does."""
    from compas_curvefold.pipeline.model import model_from_3dm

    path = case_path(name)
    if not os.path.exists(path):
        raise InputError(f"the data file of case {name!r} is missing ({path}); reinstall compas_curvefold")
    model = model_from_3dm(path)
    model.name = name
    return model
