"""Generated pleat layouts against drawn arcs, on strongly curved targets (``curvefold layout``).

Run ``python benchmarks/bench_layouts.py [--divisions 32] [--creases 8] [--counts 8,12,16,24] [--write]``
(``--write`` rewrites the README's tables between their ``layouts-table`` and
``layouts-creases-table`` markers).  Per target it
prints its curvedness (max distance of a 33 x 33 sample grid from its best-fit plane /
its bounding-box diagonal), its dome share (fraction of the parameter domain where
K > 0), and, in exact mode at the same divisions:

* ``layout``: ``pipeline.layout.generate_layout`` (seconds to trace and refine), then
  ``pipeline.fold`` of the layout (seconds);
* ``arcs``: ``pattern.concentric_arcs(count=creases + 2)`` flowed onto the target, the
  same number of curves, drawn the way a designer draws them;

each with the least median |fold| of a crease (degrees), the fidelity gain (flat sheet
on the design's best-fit plane / result, rms crease deviation), the surface gain (flat
sheet / result, rms distance to the target), what ``curvefold check`` says of the design
before the fold (foldable in place, foldable but not in place, not foldable, and in
brackets the largest difference between a crease's in-place fold, read off the creases,
and its fold in the exact result) and the exact limits that fail.  A target the
layout refuses prints the reason.  The targets: the strong hypar z = 0.3 a b (K < 0),
the freeform saddle (K < 0, skewed), the dome (K > 0), the saddle-bump (both signs) and
a rational NURBS saddle in millimetres with non-uniform knots written to a .3dm file
with rhino3dm and read back as ``curvefold layout`` reads it.  A second table folds the
strong hypar's layout and drawn arcs with each of ``--counts`` creases (the seconds
of the layout: trace, refine and fold).
"""

import argparse
import os
import tempfile
import time

from tables import README
from tables import rewrite
from tables import table

from compas_curvefold.errors import InputError
from compas_curvefold.geometry import pattern as patterns
from compas_curvefold.geometry import surfaces
from compas_curvefold.geometry.foldability import curvedness as design_curvedness
from compas_curvefold.geometry.layout import LayoutSettings
from compas_curvefold.geometry.layout import dome_fraction
from compas_curvefold.geometry.surfaces import SampleGrid
from compas_curvefold.io.rhino.read import read_surface
from compas_curvefold.io.rhino.write import write_model
from compas_curvefold.pipeline.cases import strong_hypar
from compas_curvefold.pipeline.fold import fold
from compas_curvefold.pipeline.layout import generate_layout
from compas_curvefold.pipeline.model import model_from_pattern


def rhino_saddle(folder, size=600.0):
    """``surfaces.rational_saddle``, ``size`` mm across, through a .3dm file written and read with rhino3dm."""
    path = os.path.join(folder, "rhino_saddle.3dm")
    write_model(path, surfaces.rational_saddle(size).to_nurbs(), [], units="Millimeters", as_brep=True)
    data, units, _ = read_surface(path)
    return surfaces.NurbsTargetSurface(data, name="rhino saddle"), units


def curvedness(surface):
    """Max distance of a 33 x 33 sample grid from its best-fit plane / its bounding-box diagonal."""
    return design_curvedness([SampleGrid(surface.points, surface.domain, (33, 33)).points])


def figures(report):
    return (
        f"fold {report['crease_fold_median_min']:5.1f}  fidelity {report['fidelity_gain_rms']:8.2f}  "
        f"surface {report['surface_gain_rms']:5.2f}  check {checked(report)}  "
        f"fails {','.join(report['limits_failed']) or '-'}"
    )


def checked(report):
    """``curvefold check``'s verdict of the design, short, and how far its in-place folds are from the fold's.

    "in place", "not in place" or "not foldable"; where the check reads
    in-place folds, the largest difference between a crease's median
    in-place fold and its median fold in the exact result, degrees.
    """
    check = report["foldability"]
    verdict = "in place" if check["foldable_in_place"] else ("not in place" if check["foldable"] else "not foldable")
    folds = {c["curve"]: c["median"] for c in report["crease_folds"]}
    differences = [
        abs(c["in_place_median"] - folds[c["index"]])
        for c in check["creases"]
        if c["in_place_median"] is not None and c["index"] in folds
    ]
    return f"{verdict} (±{max(differences):.2f}°)" if differences else verdict


def cell(report):
    """The README's cell of one fold: least median fold, fidelity gain, surface gain, the check's verdict."""
    return (
        f"{report['crease_fold_median_min']:.1f}°, {report['fidelity_gain_rms']:.3g}, "
        f"{report['surface_gain_rms']:.3g}, {checked(report)}"
    )


def failed(report):
    return ", ".join(report["limits_failed"]) or "none"


HEADER = (
    "target (off its plane)",
    "layout: least median fold, fidelity gain, surface gain, check",
    "drawn arcs: the same",
    "limits failed: layout",
    "limits failed: arcs",
)


def targets(folder):
    """(name, surface, units) of the five targets; the NURBS saddle goes through a .3dm file in ``folder``."""
    saddle_mm, units_mm = rhino_saddle(folder)
    return [
        ("strong hypar z = 0.3 ab", strong_hypar(), "Meters"),
        ("freeform saddle", surfaces.saddle(1.0, 0.3), "Meters"),
        ("dome", surfaces.bump(1.0, 0.35), "Meters"),
        ("saddle-bump", surfaces.saddle_bump(1.0, 0.25), "Meters"),
        ("Rhino NURBS saddle, mm, via .3dm", saddle_mm, units_mm),
    ]


def refusal(message, surface):
    """The README's short reason for a refused layout: the dome share, or the first clause of the refusal."""
    if "dome-like" in message:
        return f"K > 0 on {dome_fraction(surface):.0%}"
    if "are no design (" in message:  # the refinement did not converge and left its creases meeting
        return "not refined, " + message.split("are no design (", 1)[1].split(";")[0]
    return message.split(";")[0]


def generated(surface, units, divisions, creases, say=print):
    """The generated layout folded in exact mode: its cell, failed limits and seconds (trace, refine, fold)."""
    clock = time.perf_counter()
    try:
        layout = generate_layout(surface, LayoutSettings(creases=creases), divisions, units=units)
    except InputError as error:
        say(f"  layout  refused: {error}")
        return f"refused: {refusal(str(error), surface)}", "-", time.perf_counter() - clock
    traced = time.perf_counter() - clock
    report = fold(layout.model, divisions, "exact").report
    seconds = time.perf_counter() - clock
    say(f"  layout  {traced:5.1f} s + {seconds - traced:5.1f} s  {figures(report)}")
    return cell(report), failed(report), seconds


def drawn(surface, units, divisions, creases, say=print):
    """``creases + 2`` concentric arcs flowed onto the target, folded in exact mode: cell, failed limits, seconds."""
    clock = time.perf_counter()
    arcs = model_from_pattern(surface, patterns.concentric_arcs(count=creases + 2), units=units)
    report = fold(arcs, divisions, "exact").report
    seconds = time.perf_counter() - clock
    say(f"  arcs              {seconds:5.1f} s  {figures(report)}")
    return cell(report), failed(report), seconds


def compare(name, surface, units, divisions=32, creases=8, say=print):
    """The README row of one target: the generated layout and drawn arcs, both folded in exact mode."""
    off, dome = curvedness(surface), dome_fraction(surface)
    say(f"\n{name}: {off:.1%} off its plane, K > 0 on {dome:.0%}")
    layout, layout_failed, _ = generated(surface, units, divisions, creases, say)
    arcs, arcs_failed, _ = drawn(surface, units, divisions, creases, say)
    return [f"{name} ({off:.1%})", layout, arcs, layout_failed, arcs_failed]


COUNT_HEADER = (
    "creases",
    "layout: least median fold, fidelity gain, surface gain, check, seconds",
    "drawn arcs: the same, seconds",
    "limits failed: layout",
    "limits failed: arcs",
)


def by_count(counts, divisions=32, say=print):
    """README rows of the strong hypar's layout and drawn arcs against the number of creases."""
    rows = []
    for creases in counts:
        say(f"\nstrong hypar, {creases} creases")
        layout, layout_failed, layout_seconds = generated(strong_hypar(), "Meters", divisions, creases, say)
        arcs, arcs_failed, arcs_seconds = drawn(strong_hypar(), "Meters", divisions, creases, say)
        timed = [f"{layout}, {layout_seconds:.0f} s", f"{arcs}, {arcs_seconds:.0f} s"]
        rows.append([str(creases), *timed, layout_failed, arcs_failed])
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--divisions", type=int, default=32)
    parser.add_argument("--creases", type=int, default=8)
    parser.add_argument(
        "--counts", default="8,12,16,24", help="crease counts of the strong hypar's second table (empty: none)"
    )
    parser.add_argument("--write", action="store_true", help="rewrite the README's layouts tables")
    args = parser.parse_args()
    print(f"exact mode, {args.divisions} divisions, {args.creases} creases + 2 sheet edges")
    with tempfile.TemporaryDirectory() as folder:
        rows = [compare(*target, args.divisions, args.creases) for target in targets(folder)]
    lines = table(HEADER, rows)
    print("\n" + "\n".join(lines))
    if args.write and rewrite(README, "layouts-table", lines):
        print(f"rewrote {README.name}")
    counts = [int(c) for c in args.counts.split(",") if c]
    if counts:
        lines = table(COUNT_HEADER, by_count(counts, args.divisions))
        print("\n" + "\n".join(lines))
        if args.write and rewrite(README, "layouts-creases-table", lines):
            print(f"rewrote {README.name} (crease counts)")


if __name__ == "__main__":
    main()
