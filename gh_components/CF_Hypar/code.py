# r: compas_curvefold
"""Hypar: the hyperbolic paraboloid target surface of the reference case.

Args:
    size: Edge length of the square plan, model units (default 1).
    height: Height of the saddle, model units (default 0.25; the reference case uses 0.1).
    form: "saddle" (default) or "corners".
Returns:
    surface: The target surface as an exact degree-3 NURBS patch on u, v in [0, 1].
"""

import Grasshopper
import Rhino.Geometry as rg

from compas_curvefold.grasshopper import HyparSurface
from compas_curvefold.grasshopper import InputError
from compas_curvefold.grasshopper import exchange as conversions


class Hypar(Grasshopper.Kernel.GH_ScriptInstance):
    def RunScript(self, size, height, form):
        try:
            hypar = conversions.from_inputs(HyparSurface, size=size, height=height, form=form or None)
        except InputError as error:
            ghenv.Component.AddRuntimeMessage(Grasshopper.Kernel.GH_RuntimeMessageLevel.Error, str(error))  # noqa: F821
            return None
        ghenv.Component.Message = f"{hypar.form}, {hypar.size:g} x {hypar.size:g}"  # noqa: F821
        return conversions.surface_to_rhino(hypar.to_nurbs(), rg)
