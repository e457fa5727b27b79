"""NURBS curves and surfaces evaluated from their control net and knots.

Knots follow the OpenNURBS convention: a curve of degree p with n control
points stores n + p - 1 knots (no phantom end knots).  Weights are the
rational weights (1 for non-rational).  Control points are Euclidean (not
pre-multiplied by the weights).
"""

from dataclasses import dataclass

import numpy as np


@dataclass
class NurbsCurveData:
    """A NURBS curve as stored in a .3dm file.

    Attributes
    ----------
    degree : int
    control_points : (n, 3) float, model units
    weights : (n,) float
    knots : (n + degree - 1,) float, OpenNURBS convention
    periodic : bool
    """

    degree: int
    control_points: np.ndarray
    weights: np.ndarray
    knots: np.ndarray
    periodic: bool = False


@dataclass
class NurbsSurfaceData:
    """A NURBS surface as stored in a .3dm file.

    Attributes
    ----------
    degree_u, degree_v : int
    control_points : (nu, nv, 3) float, model units
    weights : (nu, nv) float
    knots_u : (nu + degree_u - 1,) float, OpenNURBS convention
    knots_v : (nv + degree_v - 1,) float
    """

    degree_u: int
    degree_v: int
    control_points: np.ndarray
    weights: np.ndarray
    knots_u: np.ndarray
    knots_v: np.ndarray
