# r: compas_curvefold
"""Flow Along Surface: 2D crease curves mapped onto a target surface (Rhino's FlowAlongSrf).

Args:
    curves: Planar crease curves on World XY, all open or all closed rings.
    rectangle: Base rectangle the curves lie in; x runs along u, y along v (default 0, 0 to 1, 1).
    surface: Target surface (a surface or one-face Brep).
Returns:
    creases: The crease curves on the surface, as dense polylines.
"""

import Grasshopper
import Rhino.Geometry as rg

from compas_curvefold.grasshopper import InputError
from compas_curvefold.grasshopper import exchange as conversions
from compas_curvefold.grasshopper import flow_along_surface


class FlowAlongSurface(Grasshopper.Kernel.GH_ScriptInstance):
    def RunScript(self, curves, rectangle, surface):
        try:
            pattern = conversions.pattern_from_curves(curves, rectangle)
            creases = flow_along_surface(pattern, conversions.target_surface(surface))
        except InputError as error:
            ghenv.Component.AddRuntimeMessage(Grasshopper.Kernel.GH_RuntimeMessageLevel.Error, str(error))  # noqa: F821
            return None
        ghenv.Component.Message = f"{len(creases)} creases"  # noqa: F821
        return [conversions.polyline_to_rhino(crease.points, rg) for crease in creases]
