# r: compas_curvefold
"""Export: the output folder of a run (FOLD, report, SVG, DXF, .3dm, PNG, HTML).

Args:
    folded: Folded strip mesh from Developable Strips.
    flat: Its flat pattern from Unfold.
    folder: Output folder (created if missing; its parent must exist).
    formats: File types to write, such as fold, svg, dxf, 3dm, png, json, html (default all).
    surface: Target surface, written to result.3dm (optional).
    write: Set to True to write; nothing is written while False.
Returns:
    files: The files written.
"""

import Grasshopper

from compas_curvefold.grasshopper import InputError
from compas_curvefold.grasshopper import default_writers
from compas_curvefold.grasshopper import exchange as conversions
from compas_curvefold.grasshopper import write_outputs


def writers(formats):
    """File name -> writer of the output folder, restricted to the wanted file types (extensions)."""
    available = default_writers()
    types = {name.rsplit(".", 1)[1]: name for name in available}
    wanted = {str(f).strip().lower().lstrip(".") for f in formats or [] if str(f).strip()}
    unknown = sorted(wanted - set(types))
    if unknown:
        raise InputError(f"unknown format {', '.join(unknown)}; use some of {', '.join(types)}")
    return {name: writer for name, writer in available.items() if not wanted or name.rsplit(".", 1)[1] in wanted}


class Export(Grasshopper.Kernel.GH_ScriptInstance):
    def RunScript(self, folded, flat, folder, formats, surface, write):
        if not write:
            ghenv.Component.Message = "set write to True"  # noqa: F821
            return []
        try:
            if not folder:
                raise InputError("no output folder was given; connect a folder path")
            result = conversions.result_from_strips(folded, flat)
            if surface is not None:
                result.surface = conversions.target_surface(surface)
            files = write_outputs(result, folder, writers(formats))
        except InputError as error:
            ghenv.Component.AddRuntimeMessage(Grasshopper.Kernel.GH_RuntimeMessageLevel.Error, str(error))  # noqa: F821
            return []
        ghenv.Component.Message = f"{len(files)} files written"  # noqa: F821
        return files
