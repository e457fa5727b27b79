"""What a run starts from: a target surface and crease curves, from a .3dm file, a 2D pattern or a built-in case."""

import os
from dataclasses import dataclass
from dataclasses import field
from typing import Any
from typing import List
from typing import Optional

from compas_curvefold.geometry.curves import CreaseCurve
from compas_curvefold.geometry.pattern import flow_along_surface


@dataclass
class Model:
    """What a run starts from.

    Attributes
    ----------
    curves : list of CreaseCurve
        Design crease curves in any order and orientation, model units.
    surface : target surface, optional
        The surface the creases were drawn on (``compas_curvefold.geometry.surfaces``).
    units : str
        rhino3dm unit system name.
    name : str
    found : list of str
        What the reader found (for the report and the console).
    """

    curves: List[CreaseCurve]
    surface: Optional[Any] = None
    units: str = "Meters"
    name: str = "model"
    found: List[str] = field(default_factory=list)


def model_from_pattern(surface, pattern, name="pattern", units="Meters", found=()):
    """A model from a 2D crease pattern flowed onto a target surface (FlowAlongSrf).

    Parameters
    ----------
    surface : target surface
    pattern : CreasePattern
    name : str
    units : str
        The surface's model units.
    found : sequence of str
        What the readers found, for the report.
    """
    return Model(flow_along_surface(pattern, surface), surface, units, name, list(found))


def model_from_3dm(path, surface_layer="surface", crease_layer="creases"):
    """A model from a .3dm file: the target surface and crease curves (DESIGN.md §4 "Input .3dm")."""
    from compas_curvefold.geometry.nurbs import NurbsCurve
    from compas_curvefold.geometry.surfaces import NurbsTargetSurface
    from compas_curvefold.io.rhino.read import read_model

    data = read_model(path, surface_layer=surface_layer, crease_layer=crease_layer)
    curves = []
    for name, curve in zip(data.curve_names, data.curves):
        evaluator = NurbsCurve(curve)
        curves.append(CreaseCurve(evaluator.polyline(), closed=evaluator.is_closed, name=name))
    stem = os.path.splitext(os.path.basename(path))[0]
    return Model(curves, NurbsTargetSurface(data.surface), data.units, stem, list(data.found))
