# r: compas_curvefold
"""Validate: the harness figures of a folded mesh and its flat pattern, judged against the mode's limits.

Args:
    folded: Folded strip mesh from Developable Strips.
    flat: Its flat pattern from Unfold.
    mode: Limits to judge by: kangaroo or exact (default: the folded mesh's mode).
Returns:
    report: Every figure, the stage settings and the verdict, as JSON text.
    deviation: Per-vertex |folded - flat angle sum|, degrees.
    passed: True when every judged figure meets its limit.
    failures: One line per figure that fails its limit.
    mesh: The folded mesh coloured by the deviation, pale yellow (0) to dark red (largest).
"""

import Grasshopper
import Rhino.Geometry as rg

from compas_curvefold.grasshopper import InputError
from compas_curvefold.grasshopper import angle_sum_deviation
from compas_curvefold.grasshopper import check_limits
from compas_curvefold.grasshopper import exchange as conversions


class Validate(Grasshopper.Kernel.GH_ScriptInstance):
    def RunScript(self, folded, flat, mode):
        try:
            result = conversions.result_from_strips(folded, flat)
            report = result.report
            report["mode"] = mode or report["mode"]
            failures = check_limits(report, report["mode"])
        except InputError as error:
            ghenv.Component.AddRuntimeMessage(Grasshopper.Kernel.GH_RuntimeMessageLevel.Error, str(error))  # noqa: F821
            return None, None, None, None, None
        report.update(passed=not failures, failures=failures)
        for line in failures:
            ghenv.Component.AddRuntimeMessage(Grasshopper.Kernel.GH_RuntimeMessageLevel.Warning, line)  # noqa: F821
        ghenv.Component.Message = "passed" if not failures else f"{len(failures)} limits not met"  # noqa: F821
        deviation = angle_sum_deviation(result)
        colours = conversions.deviation_colours(deviation)
        mesh = conversions.mesh_to_rhino(result.folded, result.faces, rg, colours)
        return conversions.json_text(report), deviation.tolist(), not failures, failures, mesh
