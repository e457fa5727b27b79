"""Trial designs nobody tuned the Kangaroo mode on (issue #13, "Done when").

Six designs unlike the built-in cases, each a target surface and a 2D crease
pattern: closed rings on a freeform saddle, waves on a freeform with both
curvature signs, fifteen close creases, a strongly curved hypar
(z = 0.3 a b), a near-developable near-cylinder, and a NURBS surface of a
"real" Rhino model (rational, non-uniform knots, millimetres, 600 mm across)
that ``benchmarks/bench_adaptive.py`` writes to a .3dm file with rhino3dm and
reads back like ``curvefold run`` does.
"""

from dataclasses import dataclass
from typing import Callable

import numpy as np

from compas_curvefold.geometry import pattern as patterns
from compas_curvefold.geometry import surfaces
from compas_curvefold.geometry.nurbs import NurbsSurfaceData
from compas_curvefold.pipeline.model import model_from_pattern


@dataclass
class Design:
    """A trial design.

    Attributes
    ----------
    description : str
    surface : callable
        () -> target surface.
    pattern : callable
        () -> CreasePattern.
    units : str
        rhino3dm unit system name of the model.
    """

    description: str
    surface: Callable
    pattern: Callable
    units: str = "Meters"


def near_cylinder(size=1.0, height=0.15, bend=0.06):
    """A height field arching in x like a cylinder, bent slightly along y (near-developable, K > 0 small).

    z = height (1 - a^2) + bend height (1 - b^2) with a = 2x / size, b = 2y / size.
    """
    return surfaces._height_field(size, height, lambda a, b: (1.0 - a**2) + bend * (1.0 - b**2), "near_cylinder")


def rhino_surface(size=600.0):
    """A rational degree-3 x 2 NURBS patch with non-uniform knots, ``size`` model units across (millimetres).

    Its control net is a wavy freeform: z = 0.12 size sin(pi s) cos(1.3 pi t)
    over s, t in [0, 1], with weights between 0.8 and 1.25.
    """
    nv = 5
    s = np.array([0.0, 0.12, 0.3, 0.5, 0.68, 0.88, 1.0])
    t = np.linspace(0.0, 1.0, nv)
    gs, gt = np.meshgrid(s, t, indexing="ij")
    z = 0.12 * size * np.sin(np.pi * gs) * np.cos(1.3 * np.pi * (gt - 0.5)) + 0.04 * size * gs * gt
    points = np.stack([size * (gs - 0.5), 0.8 * size * (gt - 0.5), z], axis=-1)
    weights = 1.0 + 0.25 * np.sin(2.0 * np.pi * gs) * np.cos(np.pi * gt)
    knots_u = np.array([0.0, 0.0, 0.0, 0.2, 0.45, 0.7, 1.0, 1.0, 1.0])
    knots_v = np.array([0.0, 0.0, 0.3, 0.7, 1.0, 1.0])
    return surfaces.NurbsTargetSurface(NurbsSurfaceData(3, 2, points, weights, knots_u, knots_v), name="rhino")


DESIGNS = {
    "saddle-rings": Design(
        "freeform saddle (K < 0), 6 closed rings around a hole",
        lambda: surfaces.saddle(size=1.0, height=0.12),
        lambda: patterns.concentric_rings(count=6, hole=0.35),
    ),
    "saddle-bump-waves": Design(
        "freeform with both curvature signs, 7 waves",
        lambda: surfaces.saddle_bump(size=1.0, height=0.1),
        lambda: patterns.parallel_waves(count=7, amplitude=0.03),
    ),
    "fifteen-waves": Design(
        "saddle, 15 close wavy creases (strips 6 % of the sheet wide)",
        lambda: surfaces.saddle(size=1.0, height=0.06),
        lambda: patterns.parallel_waves(count=15, amplitude=0.015),
    ),
    "hypar-strong": Design(
        "strongly curved hypar z = 0.3 a b (creases along asymptotic directions), 6 arcs",
        lambda: surfaces.HyparSurface(size=1.0, height=0.3, form="corners"),
        lambda: patterns.concentric_arcs(count=6),
    ),
    "near-cylinder": Design(
        "near-developable arch (a cylinder bent 6 %), 7 waves across it",
        near_cylinder,
        lambda: patterns.parallel_waves(count=7, amplitude=0.03),
    ),
    "rhino-nurbs": Design(
        "rational NURBS patch with non-uniform knots, 600 mm, 6 arcs (written to and read from .3dm)",
        rhino_surface,
        lambda: patterns.concentric_arcs(count=6, sweep=80.0),
        "Millimeters",
    ),
}


def design_model(name):
    """The model of a trial design, flowed from its pattern (the .3dm round trip is the caller's)."""
    design = DESIGNS[name]
    model = model_from_pattern(design.surface(), design.pattern(), name=name)
    model.units = design.units
    return model
