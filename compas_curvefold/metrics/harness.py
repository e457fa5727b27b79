"""The harness: every figure of ``report.json`` measured on a result (DESIGN.md §4).

:func:`measure` gathers the figures of :mod:`~compas_curvefold.metrics.measures`
and :mod:`~compas_curvefold.metrics.fidelity`; the untouched strip mesh at the
same divisions is the baseline developability is judged against.
"""

import numpy as np

from compas_curvefold.geometry.vectors import as3d
from compas_curvefold.geometry.vectors import bbox_diagonal
from compas_curvefold.mesh.strip import untouched_strip
from compas_curvefold.mesh.topology import edge_faces_for
from compas_curvefold.metrics.fidelity import _closed_polylines
from compas_curvefold.metrics.fidelity import crease_deviation
from compas_curvefold.metrics.fidelity import design_coverage
from compas_curvefold.metrics.fidelity import edge_samples
from compas_curvefold.metrics.measures import angle_defects
from compas_curvefold.metrics.measures import assignment_errors
from compas_curvefold.metrics.measures import clockwise_faces
from compas_curvefold.metrics.measures import edge_length_drift
from compas_curvefold.metrics.measures import face_planarity
from compas_curvefold.metrics.measures import flat_overlaps
from compas_curvefold.metrics.measures import flatness
from compas_curvefold.metrics.measures import fold_angles

_TINY = 1e-300


def untouched_baseline(result):
    """The untouched strip mesh of a result, rebuilt from its design curves.

    Every design curve is divided at equal arc length into as many vertices
    as the result has per curve; the faces are the result's faces (vertex
    ``(i, k)`` is ``i * n_per_curve + k``).

    Parameters
    ----------
    result : compas_curvefold.pipeline.fold.FoldResult
        A result whose vertices are its curves' vertices, curve by curve.

    Returns
    -------
    tuple of ((n, 3) float, (f, k) int) or None
        None when the result has no design curves or its vertex count is not
        a multiple of their number.
    """
    curves = len(result.design_curves)
    vertices = len(result.folded)
    if curves == 0 or vertices % curves:
        return None
    points = untouched_strip(result.design_curves, vertices // curves, result.closed)
    return points, np.asarray(result.faces)


def _max(values):
    """Max of an array as a float, 0.0 when empty."""
    return float(np.max(values)) if np.size(values) else 0.0


def _developability(points, faces):
    """Planarity max/RMS and angle-defect max/total of a mesh."""
    planarity = face_planarity(points, faces)
    defects = angle_defects(points, faces)
    defects = defects[~np.isnan(defects)]
    return {
        "planarity_max": _max(planarity),
        "planarity_rms": float(np.sqrt(np.mean(planarity**2))) if planarity.size else 0.0,
        "angle_defect_max": _max(defects),
        "angle_defect_total": float(defects.sum()),
    }


def _fidelity(result):
    """Crease deviation and design coverage figures (None without design curves or edges along them)."""
    along = np.isin(result.edge_kind, ["crease", "boundary"]) & (np.asarray(result.edge_curve) >= 0)
    crease_edges = np.asarray(result.edges).reshape(-1, 2)[along]
    if not len(result.design_curves) or not len(crease_edges):
        return {"crease_deviation_max": None, "crease_deviation_rms": None, "design_coverage_max": None}
    design = _closed_polylines(result.design_curves, result.closed)
    diagonal = bbox_diagonal(np.concatenate(design))
    folded = as3d(result.folded)
    deviation_max, deviation_rms = crease_deviation(edge_samples(folded, crease_edges), design, diagonal)
    return {
        "crease_deviation_max": deviation_max,
        "crease_deviation_rms": deviation_rms,
        "design_coverage_max": design_coverage(folded[crease_edges], design, diagonal),
    }


def _baseline_figures(report, baseline):
    """Figures of the untouched strip mesh and the result's gains over it."""
    points, faces = baseline
    figures = _developability(points, faces)
    return {
        "baseline_planarity_max": figures["planarity_max"],
        "planarity_gain": figures["planarity_max"] / max(report["planarity_max"], _TINY),
        "baseline_angle_defect_total": figures["angle_defect_total"],
        "angle_defect_total_ratio": report["angle_defect_total"] / max(figures["angle_defect_total"], _TINY),
    }


def measure(result, baseline=None):
    """The metrics of ``report.json`` (DESIGN.md §4) measured on a result.

    Parameters
    ----------
    result : compas_curvefold.pipeline.fold.FoldResult
        The folded mesh, its flat pattern, edges and design curves.
    baseline : tuple of ((n, 3) float, (f, k) int), optional
        The untouched strip mesh at the same divisions (see
        :func:`untouched_strip`), to judge developability against.

    Returns
    -------
    dict
        ``vertices``, ``faces``, ``planarity_max``, ``planarity_rms``,
        ``angle_defect_max`` (radians), ``angle_defect_total`` (sum of
        ``|defect|``, radians), ``edge_length_drift_max``, ``flatness_max``,
        ``flat_overlaps``, ``flat_clockwise_faces``, ``crease_deviation_max``,
        ``crease_deviation_rms``, ``design_coverage_max`` (None without design
        curves), ``fold_angle_error_max`` (degrees, recomputed dihedral vs
        stored ``fold_angle``), ``assignment_errors``; with ``baseline`` also
        ``baseline_planarity_max``, ``planarity_gain``,
        ``baseline_angle_defect_total`` and ``angle_defect_total_ratio``.
        Plain Python ints and floats.
    """
    folded = as3d(result.folded)
    faces = np.asarray(result.faces)
    edges = np.asarray(result.edges).reshape(-1, 2)
    edge_faces = edge_faces_for(faces, edges)
    inner = np.all(edge_faces >= 0, axis=1)
    computed = fold_angles(folded, faces, edges, edge_faces)
    stored = np.asarray(result.fold_angle, dtype=float)
    report = {"vertices": int(len(folded)), "faces": int(len(faces))}
    report.update(_developability(folded, faces))
    report["edge_length_drift_max"] = _max(edge_length_drift(folded, result.flat, edges))
    report["flatness_max"] = flatness(result.flat, result.diagonal)
    report["flat_overlaps"] = flat_overlaps(result.flat, faces)
    report["flat_clockwise_faces"] = clockwise_faces(result.flat, faces)
    report.update(_fidelity(result))
    report["fold_angle_error_max"] = _max(np.abs(computed - stored)[inner])
    report["assignment_errors"] = assignment_errors(folded, faces, edges, edge_faces, result.assignment, stored)
    if baseline is not None:
        report.update(_baseline_figures(report, baseline))
    return report
