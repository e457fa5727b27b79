"""The result of a run: folded mesh, flat pattern and what every writer needs.

Conventions (DESIGN.md §3):

* ``faces`` are quads, counter-clockwise in the flat frame (seen from +z).
* ``fold_angle`` is in degrees in [-180, 180], FOLD convention: positive =
  valley.  For an edge a->b with left face L, right face R (unit normals nL,
  nR in the folded frame) and d = unit(b - a): fold = -atan2((nL x nR).d, nL.nR).
  Boundary edges have fold angle 0.
* ``assignment`` is ``"B"`` on boundary edges, else ``"M"`` or ``"V"`` from the
  sign of the fold angle (rulings too, with their small true fold angle).
* ``edge_kind`` is ``"boundary"``, ``"crease"`` or ``"ruling"``.
"""

from dataclasses import dataclass
from dataclasses import field
from typing import Any
from typing import Dict
from typing import List
from typing import Optional

import numpy as np


@dataclass
class FoldResult:
    """A folded mesh and its flat pattern, with the same topology.

    Attributes
    ----------
    folded : (n, 3) float
        Folded vertex positions, model units.
    flat : (n, 2) float
        Flat pattern vertex positions, model units.
    faces : (f, 4) int
        Quad faces, counter-clockwise in ``flat``.
    edges : (e, 2) int
        Every edge once, oriented as the first face that traverses it.
    edge_kind : (e,) str
        ``"boundary"``, ``"crease"`` or ``"ruling"``.
    fold_angle : (e,) float
        Degrees, FOLD convention (module docstring).
    assignment : (e,) str
        ``"B"``, ``"M"`` or ``"V"``.
    edge_curve : (e,) int
        Index of the design curve an edge lies along (boundary and crease
        edges along a curve), -1 for rulings and end rulings.
    design_curves : list of (k, 3) float
        The design crease curves as dense polylines, in mesh order (curve 0
        and the last one are the sheet's boundary).
    closed : bool
        True when the curves are closed rings (the strips are annuli).
    units : str
        Model units name as in rhino3dm ``UnitSystem`` (``"Meters"``, ``"Millimeters"``, ...).
    report : dict
        The metrics of ``report.json`` (DESIGN.md §4) and settings.
    history : dict of str -> list of float
        Per-iteration history of the solves (movement, residuals).
    surface : object, optional
        The target surface (a ``compas_curvefold.surfaces`` object), when known.
    """

    folded: np.ndarray
    flat: np.ndarray
    faces: np.ndarray
    edges: np.ndarray
    edge_kind: np.ndarray
    fold_angle: np.ndarray
    assignment: np.ndarray
    edge_curve: np.ndarray
    design_curves: List[np.ndarray]
    closed: bool = False
    units: str = "Meters"
    report: Dict[str, Any] = field(default_factory=dict)
    history: Dict[str, List[float]] = field(default_factory=dict)
    surface: Optional[Any] = None

    @property
    def diagonal(self):
        """Bounding-box diagonal of the folded mesh, model units."""
        return float(np.linalg.norm(self.folded.max(axis=0) - self.folded.min(axis=0)))
