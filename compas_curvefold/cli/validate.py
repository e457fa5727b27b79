"""``curvefold validate``: re-measure a result from its FOLD file alone."""

from compas_curvefold.cli.run import print_table


def _validate(args):
    """Validate ``args.fold``: a pattern.fold, or an output folder holding one."""
    import os

    from compas_curvefold.io.fold import validate_fold
    from compas_curvefold.metrics.limits import verdict

    path = os.path.join(args.fold, "pattern.fold") if os.path.isdir(args.fold) else args.fold
    report, failures = validate_fold(path)
    print(f"{path}: mode {report.get('mode', 'kangaroo')}")
    print_table(report)
    for line in failures:
        print(f"  limit not met: {line}")
    print(verdict(failures))
    return 1 if failures else 0
