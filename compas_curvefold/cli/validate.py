"""``curvefold validate``: re-measure a result from its FOLD file alone."""

from compas_curvefold.cli.run import print_table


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
