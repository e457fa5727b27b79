"""The whole job: models in, a measured FoldResult out; the built-in cases.

Names are imported when first used (PEP 562), so importing
:mod:`compas_curvefold.pipeline.defaults` alone stays free of numpy and scipy.
"""

from compas_curvefold._lazy import lazy_names

_PUBLIC = {
    "DATA": "compas_curvefold.pipeline.cases",
    "CURVE_POINTS": "compas_curvefold.pipeline.cases",
    "Case": "compas_curvefold.pipeline.cases",
    "CASES": "compas_curvefold.pipeline.cases",
    "case_model": "compas_curvefold.pipeline.cases",
    "case_path": "compas_curvefold.pipeline.cases",
    "built_in_case": "compas_curvefold.pipeline.cases",
    "REFERENCE": "compas_curvefold.pipeline.defaults",
    "MODES": "compas_curvefold.pipeline.defaults",
    "DEFAULT_MODE": "compas_curvefold.pipeline.defaults",
    "WorkBudget": "compas_curvefold.pipeline.defaults",
    "check_budget": "compas_curvefold.pipeline.fold",
    "FoldResult": "compas_curvefold.pipeline.fold",
    "fold_result": "compas_curvefold.pipeline.fold",
    "Model": "compas_curvefold.pipeline.model",
    "model_from_pattern": "compas_curvefold.pipeline.model",
    "model_from_3dm": "compas_curvefold.pipeline.model",
}

__all__ = sorted(_PUBLIC)


__getattr__, __dir__ = lazy_names(globals(), _PUBLIC, ())
