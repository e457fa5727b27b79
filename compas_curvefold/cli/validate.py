"""``curvefold validate``: re-measure a result from its FOLD file alone."""

from compas_curvefold.cli.run import print_table


def _validate(args):
    """Validate ``args.fold``: a pattern.fold, or an output folder holding one."""
    import os

    from compas_curvefold.io.fold import validate_fold

    path = os.path.join(args.fold, "pattern.fold") if os.path.isdir(args.fold) else args.fold
    report, failures = validate_fold(path)
    print(f"{path}: mode {report.get('mode', 'kangaroo')}")
    print_table(report)
    if failures:
        for line in failures:
            print(f"  FAIL {line}")
        return 1
    print("  all limits met")
    return 0
