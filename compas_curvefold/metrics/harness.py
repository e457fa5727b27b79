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
from compas_curvefold.metrics.clashes import self_intersections
from compas_curvefold.metrics.fidelity import _closed_polylines
from compas_curvefold.metrics.fidelity import crease_deviation_own
from compas_curvefold.metrics.fidelity import crease_polylines
from compas_curvefold.metrics.fidelity import design_coverage
from compas_curvefold.metrics.fidelity import fidelity_gains
from compas_curvefold.metrics.fidelity import flat_sheet_baseline
from compas_curvefold.metrics.fidelity import flat_surface_baseline
from compas_curvefold.metrics.fidelity import gain
from compas_curvefold.metrics.fidelity import ruling_min_ratio
from compas_curvefold.metrics.fidelity import sheet_samples
from compas_curvefold.metrics.fidelity import surface_deviation
from compas_curvefold.metrics.measures import angle_defects
from compas_curvefold.metrics.measures import assignment_errors
from compas_curvefold.metrics.measures import clockwise_faces
from compas_curvefold.metrics.measures import crease_folds
from compas_curvefold.metrics.measures import edge_length_drift
from compas_curvefold.metrics.measures import face_planarity
from compas_curvefold.metrics.measures import flat_overlaps
from compas_curvefold.metrics.measures import flatness
from compas_curvefold.metrics.measures import fold_angles
from compas_curvefold.metrics.measures import unfolded_crease_fraction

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


def _design(result):
    """The design polylines (rings closed) and the diagonal relative figures are fractions of."""
    design = _closed_polylines(result.design_curves, result.closed)
    return design, (bbox_diagonal(np.concatenate(design)) if design else result.diagonal)


def _fold_figures(result, angles):
    """How the interior creases fold: per crease min/median/max |fold|, the least median, the unfolded fraction."""
    edge_kind, edge_curve, count = (
        np.asarray(result.edge_kind),
        np.asarray(result.edge_curve),
        len(result.design_curves),
    )
    folds = crease_folds(angles, edge_kind, edge_curve, count)
    medians = [crease["median"] for crease in folds if crease["median"] is not None]
    return {
        "crease_folds": folds,
        "crease_fold_median_min": min(medians) if medians else None,
        "unfolded_crease_fraction": unfolded_crease_fraction(angles, edge_kind, edge_curve, count),
    }


def _crease_fidelity(result, design, diagonal):
    """Each crease against its own design curve, the flat-sheet baseline, the gains and the design coverage."""
    keys = ("crease_deviation_max", "crease_deviation_rms", "flat_crease_max", "flat_crease_rms")
    figures = dict.fromkeys(keys + ("fidelity_gain_rms", "fidelity_gain_max", "design_coverage_max"))
    figures["crease_report"] = []
    along = np.asarray(result.edge_curve) >= 0
    if not design or not along.any():
        return figures
    folded, edges = as3d(result.folded), np.asarray(result.edges).reshape(-1, 2)
    polylines = crease_polylines(folded, edges, result.edge_curve, len(design))
    own = crease_deviation_own(polylines, design, diagonal)
    flat = flat_sheet_baseline(design, diagonal)
    figures.update({key: own[key] for key in keys[:2]}, **{key: flat[key] for key in keys[2:]})
    figures.update(fidelity_gains(flat, own))
    figures["design_coverage_max"] = design_coverage(folded[edges[along]], design, diagonal)
    worst_first = sorted(own["curves"], key=lambda curve: -curve["max"])
    figures["crease_report"] = [
        {"curve": c["curve"], "deviation_max": c["max"], "deviation_rms": c["rms"]} for c in worst_first
    ]
    return figures


def _surface_fidelity(result, design, diagonal, untouched):
    """The folded sheet against the target surface, and the flat-sheet baseline over the same region."""
    figures = dict.fromkeys(("surface_deviation_max", "surface_deviation_rms", "flat_surface_rms", "surface_gain_rms"))
    surface = getattr(result, "surface", None)
    if surface is None:
        return figures
    faces = np.asarray(result.faces)
    figures.update(surface_deviation(result.folded, faces, surface, diagonal))
    if design:
        region = None if untouched is None else sheet_samples(untouched, faces)
        figures["flat_surface_rms"] = flat_surface_baseline(design, surface, diagonal, region)["flat_surface_rms"]
        figures["surface_gain_rms"] = gain(figures["flat_surface_rms"], figures["surface_deviation_rms"])
    return figures


def _strip_figures(result, untouched):
    """Pinched strips (shortest ruling over its untouched length) and faces crossing each other in 3D."""
    edges = np.asarray(result.edges).reshape(-1, 2)
    across = edges[np.asarray(result.edge_curve) < 0]
    ratio = None if untouched is None else ruling_min_ratio(result.folded, untouched, across)
    return {"ruling_min_ratio": ratio, "self_intersections": self_intersections(result.folded, result.faces)}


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
        ``flat_overlaps``, ``flat_clockwise_faces``; how the creases fold:
        ``crease_folds`` (per interior crease ``curve``, ``edges``, ``min``,
        ``median``, ``max`` of ``|fold|`` in degrees and the mountain, valley
        and flat fractions), ``crease_fold_median_min``,
        ``unfolded_crease_fraction`` (crease edges folded < 1 degree); fidelity,
        each against what a flat sheet on the design's best-fit plane scores:
        ``crease_deviation_max`` / ``_rms`` (every crease polyline from its own
        design curve), ``flat_crease_max`` / ``_rms``, ``fidelity_gain_rms`` /
        ``_max``, ``design_coverage_max``, ``crease_report`` (per curve, worst
        first), ``surface_deviation_max`` / ``_rms`` (the folded sheet from the
        target surface), ``flat_surface_rms``, ``surface_gain_rms`` (None
        without design curves or a surface); ``ruling_min_ratio`` (shortest
        ruling / its untouched length, with ``baseline``),
        ``self_intersections``; ``fold_angle_error_max`` (degrees, recomputed
        vs stored ``fold_angle``), ``assignment_errors``; with ``baseline`` also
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
    design, diagonal = _design(result)
    untouched = None if baseline is None else as3d(baseline[0])
    report.update(_fold_figures(result, computed))
    report.update(_crease_fidelity(result, design, diagonal))
    report.update(_surface_fidelity(result, design, diagonal, untouched))
    report.update(_strip_figures(result, untouched))
    report["fold_angle_error_max"] = _max(np.abs(computed - stored)[inner])
    report["assignment_errors"] = assignment_errors(folded, faces, edges, edge_faces, result.assignment, stored)
    if baseline is not None:
        report.update(_baseline_figures(report, baseline))
    return report
