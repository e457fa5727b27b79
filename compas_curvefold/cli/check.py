"""``curvefold check``: what a design asks of a fold, before solving (``geometry.foldability``)."""


def verdict(report):
    """The last line of a check: whether the design folds where it is drawn, elsewhere, or not at all.

    ``report`` is ``FoldabilityReport.as_dict()``, as the check prints it and a fold's report holds it.
    """
    if report["foldable_in_place"]:
        return "foldable in place"
    if report["foldable"]:
        return "foldable, not where drawn: the creases must move off their curves (see the advice)"
    stuck = sorted({c["index"] for c in report["creases"] if c["unfoldable"]})
    parts = [f"creases {', '.join(map(str, stuck))} cannot fold" if stuck else ""]
    for key, what in (("pinches", "pinch"), ("crossings", "need crossing rulings")):
        strips = [f"{s['first']}-{s['first'] + 1}" for s in report["strips"] if s[key]]
        parts.append(f"strips {', '.join(strips)} {what}" if strips else "")
    return "not foldable: " + "; ".join(part for part in parts if part)


def _check(args):
    """Check a model from a .3dm file (or a built-in case) and print the result; exit 1 when it cannot fold."""
    from compas_curvefold.errors import InputError
    from compas_curvefold.geometry.foldability import check_design

    if args.case is not None:
        from compas_curvefold.pipeline.cases import built_in_case

        model = built_in_case(args.case)
    elif args.input is not None:
        from compas_curvefold.pipeline.model import model_from_3dm

        model = model_from_3dm(args.input, surface_layer=args.surface_layer, crease_layer=args.crease_layer)
    else:
        raise InputError("no design to check; give a .3dm file or --case NAME")
    if model.surface is None:
        raise InputError("the model has no target surface; put one on the surface layer")
    report = check_design(model.curves, model.surface)
    for line in report.lines():
        print(line)
    print(verdict(report.as_dict()))
    return 0 if report.foldable else 1
