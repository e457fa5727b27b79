"""The strongly curved cases: what they ask of a fold, and how close exact mode gets.

Run ``python benchmarks/bench_strong_cases.py [--divisions 32] [--set NAME=VALUE ...] [CASE ...]``
(``--set`` changes an ``ExactSettings`` field, e.g. ``--set fold=0``).  Per case
(default: the reference ``hypar-arcs``, ``hypar-waves`` and every case of
``cases.STRONGLY_CURVED``) it prints

* the design's curvedness: max distance of its curve points from their joint
  best-fit plane / bounding-box diagonal (what a flat sheet scores as crease
  deviation);
* :func:`compas_curvefold.foldability.check_design`'s seconds and verdict;
* ``pipeline.fold(case_model(name), divisions, mode="exact")``: seconds,
  convergence, the median |fold| of every interior crease (degrees), the
  largest of those medians, crease deviation max / rms (/ diagonal) and the
  fidelity gain curvedness / crease deviation max (1 = no better than a flat sheet);
* for ``reflected-pleat`` (a known exact fold): the result's crease deviation
  from the known fold (its own design curves, / diagonal) and its fold-angle
  error against the known fold at the nearest point of the known crease
  (median and max over the crease edges, degrees, signed angles compared up
  to one global sign: M and V swap when the sheet is seen from its back).
"""

import argparse
import time

import numpy as np

from compas_curvefold.exact.settings import ExactSettings
from compas_curvefold.geometry.foldability import check_design
from compas_curvefold.geometry.foldability import curvedness
from compas_curvefold.pipeline.cases import STRONGLY_CURVED
from compas_curvefold.pipeline.cases import case_model
from compas_curvefold.pipeline.fold import fold


def crease_fold_medians(result):
    """Median |fold| (degrees) of the crease edges of every interior crease, in mesh order."""
    kind, curve = np.asarray(result.edge_kind), np.asarray(result.edge_curve)
    creases = sorted(set(curve[kind == "crease"]))
    return [float(np.median(np.abs(result.fold_angle[(kind == "crease") & (curve == k)]))) for k in creases]


def known_fold_error(result):
    """Median and max |fold - known fold| over the crease edges of a reflected-pleat result, degrees."""
    from compas_curvefold.geometry.curves import CreaseCurve
    from compas_curvefold.pipeline.cases import _reflected_pleat

    built = _reflected_pleat()
    kind, curve = np.asarray(result.edge_kind), np.asarray(result.edge_curve)
    errors = []
    for k in sorted(set(curve[kind == "crease"])):
        mine = (kind == "crease") & (curve == k)
        mid = result.folded[result.edges[mine]].mean(axis=1)
        # the design curve k of the result is the known crease k (prepare_creases keeps the order, maybe reversed)
        best = min(
            range(1, len(built.curves3d) - 1),
            key=lambda i: (
                np.linalg.norm(built.curves3d[i] - result.design_curves[k], axis=1).min()
                + np.linalg.norm(built.curves3d[i][::-1] - result.design_curves[k], axis=1).min()
            ),
        )
        known = CreaseCurve(built.curves3d[best])
        _, s = known.closest(mid)
        segment = np.clip(np.searchsorted(known.arclength, s) - 1, 0, len(built.fold_angles[best]) - 1)
        errors.append((result.fold_angle[mine], built.fold_angles[best][segment]))
    got, known = (np.concatenate(e) for e in zip(*errors))
    # M and V swap when the sheet is seen from its other side: compare up to one global sign
    errors = min((np.abs(got - known), np.abs(got + known)), key=np.median)
    return float(np.median(errors)), float(errors.max())


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("cases", nargs="*", default=["hypar-arcs", "hypar-waves", *STRONGLY_CURVED])
    parser.add_argument("--divisions", type=int, default=32)
    parser.add_argument(
        "--set", action="append", default=[], metavar="NAME=VALUE", help="an ExactSettings field, e.g. pleat=0"
    )
    args = parser.parse_args(argv)
    settings = ExactSettings(**{k: float(v) for k, v in (item.split("=", 1) for item in args.set)})
    header = (
        f"{'case':18s} {'curved':>7s} {'check s':>7s} {'fold s':>7s} {'conv':>5s} {'max med':>7s} "
        f"{'dev max':>8s} {'dev rms':>8s} {'gain':>5s}  median |fold| per crease"
    )
    print(header)
    for name in args.cases:
        model = case_model(name)
        curved = curvedness(model.curves)
        clock = time.perf_counter()
        check_design(model.curves, model.surface)
        check_seconds = time.perf_counter() - clock
        clock = time.perf_counter()
        result = fold(model, divisions=args.divisions, mode="exact", exact_settings=settings)
        seconds = time.perf_counter() - clock
        report = result.report
        medians = crease_fold_medians(result)
        print(
            f"{name:18s} {100 * curved:6.1f}% {check_seconds:7.2f} {seconds:7.2f} {str(report['converged']):>5s} "
            f"{max(medians):7.1f} {100 * report['crease_deviation_max']:7.2f}% "
            f"{100 * report['crease_deviation_rms']:7.2f}% {curved / report['crease_deviation_max']:5.1f}  "
            + " ".join(f"{m:.1f}" for m in medians)
        )
        if name == "reflected-pleat":
            median, worst = known_fold_error(result)
            print(
                f"{'':18s} against the known fold: crease deviation {100 * report['crease_deviation_max']:.2f} % "
                f"of the diagonal (target 0.2 %), fold-angle error median {median:.1f} / max {worst:.1f} deg "
                f"(target 1 deg)"
            )


if __name__ == "__main__":
    main()
