"""What a run starts from: a target surface and crease curves, from a .3dm file, a 2D pattern or a built-in case."""

import os
from dataclasses import dataclass
from dataclasses import field
from typing import Any
from typing import List
from typing import Optional
from typing import Sequence

import numpy as np

from compas_curvefold._types import PathLike
from compas_curvefold.errors import InputError
from compas_curvefold.geometry.curves import CreaseCurve
from compas_curvefold.geometry.pattern import CreasePattern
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


def model_from_pattern(
    surface: Any, pattern: CreasePattern, name: str = "pattern", units: str = "Meters", found: Sequence[str] = ()
) -> Model:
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


def model_from_3dm(path: PathLike, surface_layer: str = "surface", crease_layer: str = "creases") -> Model:
    """A model from a .3dm file: the target surface and crease curves (DESIGN.md §4 "Input .3dm")."""
    from compas_curvefold.geometry.nurbs import NurbsCurve
    from compas_curvefold.geometry.surfaces import NurbsTargetSurface
    from compas_curvefold.io.rhino.read import read_model

    data = read_model(path, surface_layer=surface_layer, crease_layer=crease_layer)
    curves = []
    for name, curve in zip(data.curve_names, data.curves):
        evaluator = NurbsCurve(curve)
        curves.append(CreaseCurve(evaluator.polyline(), closed=evaluator.is_closed, name=name))
    surface = NurbsTargetSurface(data.surface)
    found = list(data.found) + [check_on_surface(curves, surface, data.units)]
    stem = os.path.splitext(os.path.basename(os.fsdecode(path)))[0]
    stem = stem.encode("utf-8", "surrogateescape").decode("utf-8", "replace")  # a name that is not UTF-8
    return Model(curves, surface, data.units, stem, found)


OFF_SURFACE = 0.05
"""Largest distance of a crease from the target surface, as a fraction of the model's bounding-box diagonal."""


def check_on_surface(curves, surface, units="Meters", samples=32):
    """Refuse creases drawn away from the target surface; the farthest distance as a line for the report.

    Parameters
    ----------
    curves : list of CreaseCurve
    surface : target surface
        With ``closest_uv`` and ``points`` (``compas_curvefold.geometry.surfaces``).
    units : str
        Model units' name, for the messages.
    samples : int
        Points measured along each crease.

    Returns
    -------
    str
        ``"creases lie within <d> <units> of the surface (<f> of the model's size)"``.

    Raises
    ------
    InputError
        A crease farther than :data:`OFF_SURFACE` x the model's diagonal from the surface, or a
        degenerate (zero-area) surface.
    """
    points = np.concatenate([c.at_lengths(np.linspace(0.0, c.length, samples)) for c in curves])
    grid = surface.points(np.stack(np.meshgrid(*(np.linspace(*d, 9) for d in surface.domain)), -1).reshape(-1, 2))
    everything = np.vstack([points, grid])
    size = float(np.linalg.norm(everything.max(axis=0) - everything.min(axis=0)))
    extent = np.ptp(grid, axis=0)
    if np.sort(extent)[1] <= 1e-9 * size:
        raise InputError("the target surface has no area (it is a point or a line); redraw it")
    distance = np.linalg.norm(surface.points(surface.closest_uv(points)) - points, axis=1).reshape(len(curves), -1)
    worst = distance.max(axis=1)
    far = int(np.argmax(worst))
    if worst[far] > OFF_SURFACE * size:
        name = curves[far].name or f"#{far}"
        raise InputError(
            f"crease {name} lies up to {worst[far]:.3g} {units} from the target surface ({worst[far] / size:.1%} of "
            f"the model's size, more than {OFF_SURFACE:.0%}); draw the creases on the surface (Rhino: Pull)"
        )
    return f"creases lie within {worst[far]:.3g} {units} of the surface ({worst[far] / size:.1e} of the model's size)"
