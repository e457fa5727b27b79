"""The whole job: models in, a measured FoldResult out; the built-in cases."""

from compas_curvefold.pipeline.cases import CASES
from compas_curvefold.pipeline.cases import CURVE_POINTS
from compas_curvefold.pipeline.cases import DATA
from compas_curvefold.pipeline.cases import REFERENCE
from compas_curvefold.pipeline.cases import Case
from compas_curvefold.pipeline.cases import built_in_case
from compas_curvefold.pipeline.cases import case_model
from compas_curvefold.pipeline.cases import case_path
from compas_curvefold.pipeline.fold import MODES
from compas_curvefold.pipeline.fold import FoldResult
from compas_curvefold.pipeline.fold import WorkBudget
from compas_curvefold.pipeline.fold import check_budget
from compas_curvefold.pipeline.fold import fold
from compas_curvefold.pipeline.fold import fold_result
from compas_curvefold.pipeline.model import Model
from compas_curvefold.pipeline.model import model_from_3dm
from compas_curvefold.pipeline.model import model_from_pattern

__all__ = [
    "DATA",
    "CURVE_POINTS",
    "Case",
    "CASES",
    "REFERENCE",
    "case_model",
    "case_path",
    "built_in_case",
    "FoldResult",
    "MODES",
    "fold_result",
    "fold",
    "WorkBudget",
    "check_budget",
    "Model",
    "model_from_pattern",
    "model_from_3dm",
]
