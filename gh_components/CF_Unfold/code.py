# r: compas_curvefold
"""Unfold: the folded strip mesh laid flat.

Kangaroo's OnPlane, Length, Hinge and OnCurve goals with the Zombie solver, as in the paper's Figure 4.

    Args:
        folded: Folded strip mesh from Developable Strips.
        on_plane: OnPlane strength (default 1).
        length: Length strength (default 10).
        hinge: Hinge strength (default 1).
        on_curve: OnCurve strength pulling the boundary outward (default 0.01).
        threshold: Zombie threshold, relative to the squared diagonal (default 1e-15).
        max_iterations: Most Zombie iterations (default 20000).
        mode: Solve mode (default: the folded mesh's mode).
    Returns:
        flat: The flat pattern (COMPAS mesh) for Validate and Export.
        mesh: The flat pattern as a Rhino mesh.
        mountain: Mountain creases of the flat pattern.
        valley: Valley creases of the flat pattern.
        boundary: Boundary loops of the flat pattern, outer first.
"""

import Grasshopper
import Rhino.Geometry as rg

from compas_curvefold.grasshopper import InputError
from compas_curvefold.grasshopper import UnfoldSettings
from compas_curvefold.grasshopper import exchange as conversions


class Unfold(Grasshopper.Kernel.GH_ScriptInstance):
    def RunScript(self, folded, on_plane, length, hinge, on_curve, threshold, max_iterations, mode):
        settings = conversions.from_inputs(
            UnfoldSettings,
            on_plane=on_plane,
            length=length,
            hinge=hinge,
            on_curve=on_curve,
            threshold=threshold,
            max_iterations=max_iterations,
        )
        try:
            flat = conversions.unfold_strips(folded, mode or None, settings)
        except InputError as error:
            ghenv.Component.AddRuntimeMessage(Grasshopper.Kernel.GH_RuntimeMessageLevel.Error, str(error))  # noqa: F821
            return None, None, None, None, None
        strip, _ = conversions.strip_from_compas(folded)
        flat_strip, attributes = conversions.strip_from_compas(flat)
        stage = attributes["unfold"]
        if stage["converged"] is False:
            ghenv.Component.AddRuntimeMessage(  # noqa: F821
                Grasshopper.Kernel.GH_RuntimeMessageLevel.Warning,
                "the Zombie solve stopped at max_iterations before its threshold; raise max_iterations",
            )
        ghenv.Component.Message = f"{attributes['unfold_mode']}, {stage['iterations']} iterations"  # noqa: F821
        mountain, valley, boundary = conversions.pattern_lines(conversions.fold_result(strip, flat_strip.vertices), rg)
        mesh = conversions.mesh_to_rhino(flat_strip.vertices, flat_strip.faces, rg)
        return flat, mesh, mountain, valley, boundary
