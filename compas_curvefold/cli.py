"""The ``curvefold`` command (DESIGN.md §4 "CLI").

Exit codes: 0 success, 1 validation failed, 2 bad input (one line
``error: ...`` on stderr, no traceback, nothing written).
"""

import argparse
import os
import sys
import time

from compas_curvefold import __version__
from compas_curvefold.cases import REFERENCE
from compas_curvefold.errors import InputError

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


class _Parser(argparse.ArgumentParser):
    """argparse that reports usage errors as one ``error:`` line with exit code 2."""

    def error(self, message):
        raise InputError(f"{message}; see 'curvefold {self.prog.split()[-1]} --help'")


def _whole_number(least, example):
    """An argparse type: a whole number >= ``least``."""

    def convert(text):
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number; give e.g. {example}") from None
        if value < least:
            raise argparse.ArgumentTypeError(f"{value} is too small; give at least {least}")
        return value

    return convert


def _scale(text):
    """An argparse type: a model scale as "1:20" or a number (0.05)."""
    try:
        if ":" in text:
            model, real = (float(v) for v in text.split(":"))
            value = model / real
        else:
            value = float(text)
    except (ValueError, ZeroDivisionError):
        raise argparse.ArgumentTypeError(f"{text!r} is not a scale; give e.g. 1:20 or 0.05") from None
    if not value > 0 or value != value or value == float("inf"):
        raise argparse.ArgumentTypeError(f"{text!r} is not a positive scale; give e.g. 1:20")
    return value


def _sheet(text):
    """An argparse type: a sheet size "600x400" in millimetres."""
    try:
        width, height = (float(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text!r} is not a sheet size; give width x height in mm, e.g. 600x400"
        ) from None
    if not (width > 0 and height > 0):
        raise argparse.ArgumentTypeError(f"sheet {text!r} has no area; give e.g. 600x400")
    return width, height


def _build_parser():
    parser = _Parser(prog="curvefold", description="Curved-crease folding on freeform surfaces.")
    parser.add_argument("--version", action="version", version=f"compas_curvefold {__version__}")
    commands = parser.add_subparsers(dest="command", parser_class=_Parser)

    def solve_options(p):
        p.add_argument("--out", default=None, help="output folder (default: ./curvefold-<name>)")
        p.add_argument(
            "--mode", default="exact", help="exact (exactly developable, default) or kangaroo (the paper's goals)"
        )
        p.add_argument("--divisions", type=_whole_number(2, 32), default=32, help="segments along every crease (>= 2)")
        p.add_argument(
            "--iterations", type=_whole_number(1, 2000), default=None, help="generation iterations (kangaroo mode)"
        )
        p.add_argument("--scale", type=_scale, default=1.0, help="model scale of the drawings, e.g. 1:20 (default 1:1)")
        p.add_argument(
            "--sheet", type=_sheet, default=None, help="split the pattern onto sheets of WxH mm, e.g. 600x400"
        )
        p.add_argument("--quiet", action="store_true", help="print only the final table")

    demo = commands.add_parser("demo", help="the built-in hyperbolic paraboloid case, end to end")
    demo.add_argument("--case", default=REFERENCE, help="built-in case (see 'curvefold cases')")
    solve_options(demo)
    run = commands.add_parser("run", help="a target surface and crease curves from a .3dm file")
    run.add_argument("input", help="the .3dm file")
    run.add_argument("--surface-layer", default="surface")
    run.add_argument("--crease-layer", default="creases")
    solve_options(run)
    validate = commands.add_parser("validate", help="re-measure a result from its pattern.fold")
    validate.add_argument("fold", help="path to pattern.fold")
    serve = commands.add_parser("serve", help="Hops server for Grasshopper / Rhino.Compute")
    serve.add_argument("--host", default="127.0.0.1")
    serve.add_argument("--port", type=int, default=5000)
    commands.add_parser("cases", help="list the built-in cases")
    return parser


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


def _solve_and_write(model, args, say):
    from compas_curvefold.develop import DevelopSettings
    from compas_curvefold.metrics import check_limits
    from compas_curvefold.pipeline import check_output_dir
    from compas_curvefold.pipeline import default_writers
    from compas_curvefold.pipeline import fold
    from compas_curvefold.pipeline import sheet_writers
    from compas_curvefold.pipeline import write_outputs

    out = args.out or os.path.join(os.getcwd(), f"curvefold-{model.name}")
    check_output_dir(out)
    settings = DevelopSettings() if args.iterations is None else DevelopSettings(iterations=args.iterations)
    say(f"{len(model.curves)} creases, {args.divisions} divisions, mode {args.mode}")
    clock = time.perf_counter()
    result = fold(model, divisions=args.divisions, mode=args.mode, develop_settings=settings, progress=_progress(say))
    result.report["scale"] = args.scale
    writers = default_writers()
    if args.sheet is not None:
        writers.update(sheet_writers(result, args.sheet, args.scale))
        say(f"split onto {result.report['sheets']['sheets']} sheet(s) of {args.sheet[0]:g} x {args.sheet[1]:g} mm")
    written = write_outputs(result, out, writers)
    say(f"done in {time.perf_counter() - clock:.1f} s; wrote {len(written)} files to {out}")
    print_table(result.report)
    print_crease_moves(result.report)
    failures = check_limits(result.report, result.report["mode"])
    for line in failures:
        print(f"  limit not met: {line}")
    return 0


def _demo(args, say):
    from compas_curvefold.cases import built_in_case

    model = built_in_case(args.case)
    say(f"built-in case {args.case}: {model.name}")
    return _solve_and_write(model, args, say)


def _run(args, say):
    from compas_curvefold.pipeline import model_from_3dm

    model = model_from_3dm(args.input, surface_layer=args.surface_layer, crease_layer=args.crease_layer)
    say(f"read {args.input}:")
    for line in model.found:
        say(f"  {line}")
    return _solve_and_write(model, args, say)


def _validate(args):
    from compas_curvefold.io.fold import validate_fold

    report, failures = validate_fold(args.fold)
    print(f"{args.fold}: mode {report.get('mode', 'kangaroo')}")
    print_table(report)
    if failures:
        for line in failures:
            print(f"  FAIL {line}")
        return 1
    print("  all limits met")
    return 0


def _cases():
    from compas_curvefold.cases import CASES

    for name, case in CASES.items():
        print(f"{name:18s} {case.description}")
    return 0


def main(argv=None):
    """Entry point of the ``curvefold`` command; returns the exit code."""
    parser = _build_parser()
    try:
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help()
            return 2
        if args.command == "validate":
            return _validate(args)
        if args.command == "cases":
            return _cases()
        if args.command == "serve":
            from compas_curvefold.hops import serve

            serve(args.host, args.port)
            return 0
        say = _printer(args.quiet)
        return _demo(args, say) if args.command == "demo" else _run(args, say)
    except InputError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("error: interrupted; nothing more was written", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
