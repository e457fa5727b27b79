"""The limits a result must meet, per mode, and the judge of a report against them."""

from compas_curvefold.errors import InputError

# The figures a result must meet, per mode: key -> (operator, limit).  ``fold_angle_error_max``
# (degrees) compares the stored fold angles with those recomputed from the folded form.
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
        "crease_deviation_rms": ("<=", 0.01),
        "design_coverage_max": ("<=", 0.03),
        "assignment_errors": ("==", 0),
        "flat_clockwise_faces": ("==", 0),
        "fold_angle_error_max": ("<=", 1e-6),
    },
}


PASSES = {
    ">=": lambda value, limit: value >= limit,
    "<=": lambda value, limit: value <= limit,
    "==": lambda value, limit: value == limit,
}


_NEGATION = {">=": "<", "<=": ">", "==": "!="}


def check_limits(report, mode):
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
        the report passes. A figure that is absent or None (no baseline, no
        design curves) is not judged; NaN fails.
    """
    if mode not in LIMITS:
        raise InputError(f"unknown mode {mode!r}; use one of {', '.join(sorted(LIMITS))}")
    failures = []
    for key, (operator, limit) in LIMITS[mode].items():
        value = report.get(key)
        if value is None or PASSES[operator](value, limit):
            continue
        failures.append(f"{key} {value:.3g} {_NEGATION[operator]} {limit:g}")
    return failures
