"""The paper's method: Kangaroo's goals and solver, the developable-strip generation and the Zombie unfolding."""

from compas_curvefold.kangaroo.develop import DevelopResult
from compas_curvefold.kangaroo.develop import DevelopSettings
from compas_curvefold.kangaroo.develop import crossed_quads
from compas_curvefold.kangaroo.develop import develop
from compas_curvefold.kangaroo.develop import developability_monitor
from compas_curvefold.kangaroo.develop import developability_score
from compas_curvefold.kangaroo.develop import generation_goals
from compas_curvefold.kangaroo.goals import Anchor
from compas_curvefold.kangaroo.goals import EqualLength
from compas_curvefold.kangaroo.goals import Goal
from compas_curvefold.kangaroo.goals import Hinge
from compas_curvefold.kangaroo.goals import Length
from compas_curvefold.kangaroo.goals import OnCurve
from compas_curvefold.kangaroo.goals import OnPlane
from compas_curvefold.kangaroo.goals import Planarize
from compas_curvefold.kangaroo.goals import hinge_angles
from compas_curvefold.kangaroo.solver import KangarooSolver
from compas_curvefold.kangaroo.solver import Ramp
from compas_curvefold.kangaroo.solver import SolveResult
from compas_curvefold.kangaroo.solver import run
from compas_curvefold.kangaroo.solver import zombie
from compas_curvefold.kangaroo.unfold import UnfoldResult
from compas_curvefold.kangaroo.unfold import UnfoldSettings
from compas_curvefold.kangaroo.unfold import drift_monitor
from compas_curvefold.kangaroo.unfold import outward_targets
from compas_curvefold.kangaroo.unfold import unfold
from compas_curvefold.kangaroo.unfold import unfolding_goals

__all__ = [
    "DevelopSettings",
    "DevelopResult",
    "generation_goals",
    "crossed_quads",
    "developability_monitor",
    "developability_score",
    "develop",
    "Goal",
    "Anchor",
    "OnCurve",
    "OnPlane",
    "Planarize",
    "EqualLength",
    "Length",
    "hinge_angles",
    "Hinge",
    "Ramp",
    "SolveResult",
    "KangarooSolver",
    "run",
    "zombie",
    "UnfoldSettings",
    "UnfoldResult",
    "outward_targets",
    "unfolding_goals",
    "drift_monitor",
    "unfold",
]
