"""``curvefold cases``: the built-in cases."""


def _cases():
    from compas_curvefold.pipeline.cases import CASES

    for name, case in CASES.items():
        print(f"{name:18s} {case.description}")
    return 0
