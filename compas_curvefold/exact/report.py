"""What the exact solve reports per design curve."""

import numpy as np

from compas_curvefold.geometry.curves import CurveSet
from compas_curvefold.metrics.fidelity import EDGE_SAMPLES
from compas_curvefold.metrics.fidelity import edge_samples


def crease_report(folded, mesh, curves, diagonal):
    """Per design curve: max and rms distance of its crease polyline to the curve / ``diagonal``, worst first.

    Measured, as :func:`compas_curvefold.metrics.crease_deviation`, at the
    vertices and at points spread along the edges (:func:`~compas_curvefold.metrics.edge_samples`).

    Parameters
    ----------
    folded : (n, 3) float
        Folded positions, model units.
    mesh : StripMesh
    curves : list of CreaseCurve
        Design curves in mesh order.
    diagonal : float
        Bounding-box diagonal of the design curves, model units.

    Returns
    -------
    list of dict
        ``curve``, ``name``, ``deviation_max``, ``deviation_rms``.
    """
    edges, edge_curve = mesh.curve_edges()
    points = edge_samples(folded, edges)
    curve_of = np.concatenate([mesh.vertex_curve[np.unique(edges)], np.repeat(edge_curve, EDGE_SAMPLES - 1)])
    foot, _ = CurveSet(curves).closest(points, curve_of)
    distance = np.linalg.norm(points - foot, axis=1) / diagonal
    per_max = np.zeros(len(curves))
    np.maximum.at(per_max, curve_of, distance)
    per_rms = np.sqrt(np.bincount(curve_of, weights=distance**2, minlength=len(curves)) / np.bincount(curve_of))
    order = np.argsort(-per_max, kind="stable")
    return [
        {
            "curve": int(i),
            "name": curves[i].name,
            "deviation_max": float(per_max[i]),
            "deviation_rms": float(per_rms[i]),
        }
        for i in order
    ]
