"""The limits a result must meet, per mode, and the judge of a report against them.

Every limit of exact mode is one a flat sheet laid on the design fails: the
developability limits hold to round-off, and the fold limits ask every
interior crease to fold (its median ``|fold|`` at least 2 degrees) and the
sheet to follow the design and the target at least three times closer than a
flat sheet on the design's best-fit plane does (DESIGN.md §3).
"""

from typing import Any
from typing import Dict
from typing import List

from compas_curvefold.errors import InputError

LIMITS = {
    "kangaroo": {
        "planarity_gain": (">=", 3.0),
        "angle_defect_max": ("<=", 0.05),
        "edge_length_drift_max": ("<=", 0.03),
        "flatness_max": ("<=", 1e-12),
        "flat_overlaps": ("==", 0),
        "crease_deviation_max": ("<=", 0.005),
        "design_coverage_max": ("<=", 0.01),
        "assignment_errors": ("==", 0),
        "fold_angle_error_max": ("<=", 1e-3),
    },
    "exact": {
        "planarity_max": ("<=", 1e-10),
        "angle_defect_max": ("<=", 1e-10),
        "edge_length_drift_max": ("<=", 1e-12),
        "flatness_max": ("<=", 1e-12),
        "flat_overlaps": ("==", 0),
        "crease_deviation_max": ("<=", 0.03),
        "design_coverage_max": ("<=", 0.03),
        "assignment_errors": ("==", 0),
        "flat_clockwise_faces": ("==", 0),
        "crease_fold_median_min": (">=", 2.0),
        "fidelity_gain_rms": (">=", 3.0),
        "surface_gain_rms": (">=", 3.0),
        "ruling_min_ratio": (">=", 0.05),
        "self_intersections": ("==", 0),
        "fold_angle_error_max": ("<=", 1e-6),
    },
}
"""The figures a result must meet, per mode: report key -> (operator, limit).  ``fold_angle_error_max``
(degrees) compares the stored fold angles with those recomputed from the folded form."""


PASSES = {
    ">=": lambda value, limit: value >= limit,
    "<=": lambda value, limit: value <= limit,
    "==": lambda value, limit: value == limit,
}


_NEGATION = {">=": "<", "<=": ">", "==": "!="}


def check_limits(report: Dict[str, Any], mode: str) -> List[str]:
    """The figures of a report that fail the limits of a mode.

    Parameters
    ----------
    report : dict
        As from :func:`measure`.
    mode : str
        ``"kangaroo"`` or ``"exact"`` (a key of :data:`LIMITS`).

    Returns
    -------
    list of str
        One line per failure, such as ``"planarity_gain 2.1 < 3"``; empty when
        the report passes.  A figure that is absent or None (no design curves
        or target surface to judge by, a planar design) fails as "cannot be
        judged": a result that cannot be judged never passes; NaN fails.
    """
    if mode not in LIMITS:
        raise InputError(f"unknown mode {mode!r}; use one of {', '.join(sorted(LIMITS))}")
    failures = []
    for key, (operator, limit) in LIMITS[mode].items():
        value = report.get(key)
        if value is None:
            failures.append(f"{key} cannot be judged (no design curves, no target surface or a planar design)")
        elif not PASSES[operator](value, limit):
            failures.append(f"{key} {value:.3g} {_NEGATION[operator]} {limit:g}")
    return failures


def failed_names(failures):
    """The report keys named by the lines of :func:`check_limits`, in order."""
    return [line.split(" ", 1)[0] for line in failures]


def verdict(failures):
    """The last line a run or a validation prints: ``all limits met`` or ``limits not met: <keys>``."""
    return "all limits met" if not failures else "limits not met: " + ", ".join(failed_names(failures))
