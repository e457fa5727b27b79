"""``curvefold cases``: the built-in cases."""


def _cases():
    """Print every built-in case: name, description, and the path of its .3dm file (the default marked)."""
    from compas_curvefold.pipeline.cases import CASES
    from compas_curvefold.pipeline.cases import REFERENCE
    from compas_curvefold.pipeline.cases import case_path

    for name, case in CASES.items():
        mark = " (default)" if name == REFERENCE else ""
        print(f"{name:18s} {case.description}{mark}")
        print(f"{'':18s} {case_path(name)}")
    return 0
