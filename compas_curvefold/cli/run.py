"""``curvefold run`` and ``curvefold demo``: fold a model, write the output folder, print the harness figures."""

import os
import sys
import time

TABLE_KEYS = (
    ("planarity_max", "max face planarity (/ mean diagonal)"),
    ("baseline_planarity_max", "  untouched strip mesh"),
    ("planarity_gain", "  gain (untouched / result)"),
    ("angle_defect_max", "max angle defect (rad)"),
    ("angle_defect_total", "total |angle defect| (rad)"),
    ("baseline_angle_defect_total", "  untouched strip mesh"),
    ("edge_length_drift_max", "max edge-length drift folded->flat"),
    ("flatness_max", "flatness of the flat pattern (/ diagonal)"),
    ("flat_overlaps", "overlapping flat faces"),
    ("crease_deviation_max", "max crease deviation (/ diagonal)"),
    ("crease_deviation_rms", "rms crease deviation (/ diagonal)"),
    ("design_coverage_max", "design curves uncovered (/ diagonal)"),
)


def print_crease_moves(report, count=3, out=None):
    """The creases that moved most from their design curves (exact mode reports them per crease)."""
    out = out or sys.stdout
    moves = report.get("crease_report") or []
    if moves:
        worst = ", ".join(f"{m['name'] or m['curve']} {m['deviation_max']:.2%}" for m in moves[:count])
        print(f"  creases that moved most (max / diagonal): {worst}", file=out)


def _printer(quiet):
    def say(text):
        if not quiet:
            print(text, flush=True)

    return say


def _progress(say):
    def progress(stage, i, total):
        say(f"  {stage:8s} {i:6d} / {total} {'levels' if stage == 'exact' else 'iterations'}")

    return progress


def print_table(report, out=None):
    """The harness figures as a short aligned table (on stdout by default)."""
    out = out or sys.stdout
    width = max(len(label) for _, label in TABLE_KEYS)
    for key, label in TABLE_KEYS:
        value = report.get(key)
        if value is None:
            continue
        text = f"{value:.3e}" if isinstance(value, float) else str(value)
        print(f"  {label:<{width}}  {text}", file=out)


def _solve_and_write(model, args, say, inputs=()):
    """Fold a model into ``--out`` (checked and locked before the solve); 0 when every limit is met, else 1."""
    from compas_curvefold.io.outputs import OutputFolder
    from compas_curvefold.io.outputs import default_writers
    from compas_curvefold.io.outputs import sheet_writers
    from compas_curvefold.kangaroo.develop import DevelopSettings
    from compas_curvefold.metrics.limits import check_limits
    from compas_curvefold.pipeline.fold import WorkBudget
    from compas_curvefold.pipeline.fold import fold

    out = args.out or os.path.join(os.getcwd(), f"curvefold-{model.name}")
    settings = DevelopSettings() if args.iterations is None else DevelopSettings(iterations=args.iterations)
    budget = WorkBudget(max_memory_mb=args.max_memory)
    with OutputFolder(out, inputs=inputs, force=args.force) as target:
        say(f"{len(model.curves)} creases, {args.divisions} divisions, mode {args.mode}")
        clock = time.perf_counter()
        result = fold(
            model,
            divisions=args.divisions,
            mode=args.mode,
            develop_settings=settings,
            progress=_progress(say),
            budget=budget,
        )
        result.report["scale"] = args.scale
        writers = default_writers()
        if args.sheet is not None:
            writers.update(sheet_writers(result, args.sheet, args.scale))
            say(f"split onto {result.report['sheets']['sheets']} sheet(s) of {args.sheet[0]:g} x {args.sheet[1]:g} mm")
        written = target.commit(result, writers)
    say(f"done in {time.perf_counter() - clock:.1f} s; wrote {len(written)} files to {out}")
    print_table(result.report)
    print_crease_moves(result.report)
    failures = check_limits(result.report, result.report["mode"])
    for line in failures:
        print(f"  limit not met: {line}")
    if failures:
        print(f"limits failed: {', '.join(line.split()[0] for line in failures)}")
    return 1 if failures else 0


def _demo(args, say):
    from compas_curvefold.pipeline.cases import built_in_case

    model = built_in_case(args.case)
    say(f"built-in case {args.case}: {model.name}")
    return _solve_and_write(model, args, say)


def _run(args, say):
    from compas_curvefold.pipeline.model import model_from_3dm

    model = model_from_3dm(args.input, surface_layer=args.surface_layer, crease_layer=args.crease_layer)
    say(f"read {args.input}:")
    for line in model.found:
        say(f"  {line}")
    return _solve_and_write(model, args, say, inputs=[args.input])
