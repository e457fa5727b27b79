"""The harness: developability, isometry and fidelity figures of a result, and the limits they must meet."""

from compas_curvefold.metrics.fidelity import EDGE_SAMPLES
from compas_curvefold.metrics.fidelity import crease_deviation
from compas_curvefold.metrics.fidelity import design_coverage
from compas_curvefold.metrics.fidelity import distance_to_polylines
from compas_curvefold.metrics.fidelity import edge_samples
from compas_curvefold.metrics.harness import measure
from compas_curvefold.metrics.harness import untouched_baseline
from compas_curvefold.metrics.limits import LIMITS
from compas_curvefold.metrics.limits import PASSES
from compas_curvefold.metrics.limits import check_limits
from compas_curvefold.metrics.measures import angle_defects
from compas_curvefold.metrics.measures import assign_mountain_valley
from compas_curvefold.metrics.measures import assignment_errors
from compas_curvefold.metrics.measures import clockwise_faces
from compas_curvefold.metrics.measures import corner_angle_sums
from compas_curvefold.metrics.measures import dihedral_angles
from compas_curvefold.metrics.measures import edge_length_drift
from compas_curvefold.metrics.measures import edge_lengths
from compas_curvefold.metrics.measures import face_planarity
from compas_curvefold.metrics.measures import flat_overlaps
from compas_curvefold.metrics.measures import flatness
from compas_curvefold.metrics.measures import fold_angles

__all__ = [
    "EDGE_SAMPLES",
    "distance_to_polylines",
    "edge_samples",
    "crease_deviation",
    "design_coverage",
    "untouched_baseline",
    "measure",
    "LIMITS",
    "PASSES",
    "check_limits",
    "corner_angle_sums",
    "angle_defects",
    "face_planarity",
    "clockwise_faces",
    "fold_angles",
    "assign_mountain_valley",
    "edge_lengths",
    "edge_length_drift",
    "assignment_errors",
    "flatness",
    "flat_overlaps",
    "dihedral_angles",
]
