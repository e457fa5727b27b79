"""Exact mode on every built-in case, beside what a flat sheet laid on the design scores: the README's table.

``python benchmarks/cases_table.py [--divisions 32] [--cases a,b,...]`` folds every built-in case
(``pipeline.cases.CASES``) in exact mode, default settings, and prints a Markdown table:
how far the design lies off its best-fit plane (max / diagonal), how much the interior creases
fold (the least median |fold| over them), the result's rms crease deviation and rms distance to
the target beside a flat sheet's, the gains, the developability figures, seconds and the limits
that fail.  Seconds are wall time of ``fold`` on this machine.
"""

import argparse
import time

from compas_curvefold.geometry.foldability import curvedness
from compas_curvefold.pipeline.cases import CASES
from compas_curvefold.pipeline.cases import case_model
from compas_curvefold.pipeline.fold import fold

HEADER = (
    "| case | off its plane | least median fold | crease rms: result / flat sheet | fidelity gain "
    "| target rms: result / flat sheet | surface gain | planarity | angle defect | drift | seconds | limits |"
)


def percent(value):
    """A relative figure as a percentage with three digits."""
    return f"{100 * value:.3g} %"


def row(name, divisions):
    """One case folded and measured, as a Markdown table row."""
    model = case_model(name)
    clock = time.perf_counter()
    report = fold(model, divisions=divisions, mode="exact").report
    seconds = time.perf_counter() - clock
    failed = ", ".join(report["limits_failed"]) or "all met"
    cells = [
        name,
        percent(curvedness(model.curves)),
        f"{report['crease_fold_median_min']:.1f}°",
        f"{percent(report['crease_deviation_rms'])} / {percent(report['flat_crease_rms'])}",
        f"{report['fidelity_gain_rms']:.2f}",
        f"{percent(report['surface_deviation_rms'])} / {percent(report['flat_surface_rms'])}",
        f"{report['surface_gain_rms']:.2f}",
        f"{report['planarity_max']:.1e}",
        f"{report['angle_defect_max']:.1e}",
        f"{report['edge_length_drift_max']:.1e}",
        f"{seconds:.1f}",
        failed,
    ]
    return "| " + " | ".join(cells) + " |"


def main(argv=None):
    """Print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--divisions", type=int, default=32)
    parser.add_argument("--cases", default=",".join(CASES), help="comma-separated case names")
    args = parser.parse_args(argv)
    print(HEADER)
    print("|" + "---|" * HEADER.count(" | ") + "---|")
    for name in args.cases.split(","):
        print(row(name, args.divisions), flush=True)


if __name__ == "__main__":
    main()
