# r: compas_curvefold
"""Crease Pattern: a built-in 2D curved-crease pattern in a base rectangle.

Args:
    family: waves (default), rings or arcs.
    count: Number of curves, at least 2 (default 7).
    amplitude: waves: largest wave amplitude (default 0.04).
    periods: waves: wave periods across the rectangle (default 1).
    hole: rings: innermost ring size as a fraction of the outermost (default 0.25).
    sweep: arcs: degrees swept by the outermost arc (default 100).
    rectangle: Base rectangle on World XY (default 0, 0 to 1, 1).
Returns:
    curves: The pattern's curves as polylines on World XY, in order.
    rectangle: The base rectangle as a closed polyline.
"""

import Grasshopper
import Rhino.Geometry as rg

from compas_curvefold.grasshopper import InputError
from compas_curvefold.grasshopper import crease_pattern
from compas_curvefold.grasshopper import exchange as conversions

# The inputs that shape each family; the others do not apply to it.
FAMILY_OPTIONS = {"waves": ("amplitude", "periods"), "rings": ("hole",), "arcs": ("sweep",)}


class CreasePatternComponent(Grasshopper.Kernel.GH_ScriptInstance):
    def RunScript(self, family, count, amplitude, periods, hole, sweep, rectangle):
        family = family or "waves"
        given = {"amplitude": amplitude, "periods": periods, "hole": hole, "sweep": sweep}
        options = {name: given[name] for name in FAMILY_OPTIONS.get(family, ()) if given[name] is not None}
        try:
            bounds = conversions.rectangle_bounds(rectangle)
            pattern = crease_pattern(family, 7 if count is None else count, rectangle=bounds, **options)
        except InputError as error:
            ghenv.Component.AddRuntimeMessage(Grasshopper.Kernel.GH_RuntimeMessageLevel.Error, str(error))  # noqa: F821
            return None, None
        unused = [name for name, value in given.items() if value is not None and name not in options]
        if unused:
            ghenv.Component.AddRuntimeMessage(  # noqa: F821
                Grasshopper.Kernel.GH_RuntimeMessageLevel.Remark, f"{', '.join(unused)} do not apply to {family}"
            )
        ghenv.Component.Message = f"{family}, {len(pattern.curves)} curves"  # noqa: F821
        curves = [conversions.polyline_to_rhino(curve, rg) for curve in pattern.curves]
        return curves, conversions.rectangle_to_rhino(pattern.rectangle, rg)
