"""``curvefold validate``: re-measure a result from its FOLD file alone."""

from compas_curvefold.cli.run import print_table


def _validate(args):
    from compas_curvefold.io.fold import validate_fold
    from compas_curvefold.metrics.limits import verdict

    report, failures = validate_fold(args.fold)
    print(f"{args.fold}: mode {report.get('mode', 'kangaroo')}")
    print_table(report)
    for line in failures:
        print(f"  limit not met: {line}")
    print(verdict(failures))
    return 1 if failures else 0
