"""``result.3dm``: the folded model and its flat pattern side by side, as Rhino layers.

Layers (DESIGN.md §4), each with its display colour:

* ``target_surface``: the target NURBS surface, when given;
* ``design_creases``: the design curves as polylines ("design curve <i>");
* ``folded_mesh``: the folded quad mesh;
* ``rulings``: the folded rulings as lines ("ruling <j>");
* ``flat_pattern``: the flat pattern as a quad mesh in the XY plane;
* ``flat_mountain``, ``flat_valley``: one polyline per crease run ("crease <i>");
* ``flat_boundary``: the closed boundary loops ("boundary outer", "boundary hole").

The flat pattern lies beside the model: shifted in +x so that it starts one
margin (a tenth of the folded diagonal) past the folded model's bounding box,
and aligned with its lowest y.  The shift is stored as the user string
``flat_offset`` (JSON ``[dx, dy]``) on every flat object.  Model units are
``result.units``.  rhino3dm stores mesh vertices as float32, so each mesh also
carries its exact float64 vertices as the user string ``vertices_json`` (JSON
list of ``[x, y, z]``, the flat one without the shift).  Crease curves carry
``crease_index``, ``assignment`` (M/V), ``run_index``, ``fold_angle_deg`` (the
mean), ``fold_angle_deg_min``, ``fold_angle_deg_max`` and ``fold_angles_deg``
(JSON, one per edge along the run).
"""

import json

import numpy as np
import rhino3dm

from compas_curvefold import nurbs
from compas_curvefold.errors import InputError
from compas_curvefold.io.drawing import boundary_loops
from compas_curvefold.io.drawing import crease_runs
from compas_curvefold.io.drawing import fold_angle_summary
from compas_curvefold.io.drawing import ruling_edges

LAYER_COLOURS = {
    "target_surface": (150, 190, 230, 255),
    "design_creases": (0, 160, 80, 255),
    "folded_mesh": (200, 200, 200, 255),
    "rulings": (200, 160, 0, 255),
    "flat_pattern": (225, 225, 225, 255),
    "flat_mountain": (255, 0, 0, 255),
    "flat_valley": (0, 0, 255, 255),
    "flat_boundary": (0, 0, 0, 255),
}
ARCHIVE_VERSION = 7


def write_result_3dm(path, result, surface_data=None):
    """Write the folded model, its rulings, design curves and flat pattern to a .3dm file.

    Parameters
    ----------
    path : str or os.PathLike
    result : FoldResult
    surface_data : compas_curvefold.nurbs.NurbsSurfaceData, optional
        The target surface, written on ``target_surface``.

    Returns
    -------
    dict of str -> int
        Objects written per layer.
    """
    model = rhino3dm.File3dm()
    model.Settings.ModelUnitSystem = _unit_system(result.units)
    layers = {name: _add_layer(model, name, colour) for name, colour in LAYER_COLOURS.items()}
    counts = dict.fromkeys(LAYER_COLOURS, 0)

    def add(layer, geometry, name, strings=None):
        attributes = rhino3dm.ObjectAttributes()
        attributes.LayerIndex = layers[layer]
        attributes.Name = name
        for key, value in (strings or {}).items():
            attributes.SetUserString(key, value)
        model.Objects.Add(geometry, attributes)
        counts[layer] += 1

    if surface_data is not None:
        add("target_surface", nurbs.surface_data_to_rhino(surface_data), "target surface")
    _add_design_curves(add, result)
    add("folded_mesh", _mesh(result.folded, result.faces), "folded mesh", {"vertices_json": _json(result.folded)})
    _add_rulings(add, result)
    offset = flat_offset(result)
    flat = np.column_stack([result.flat + offset, np.zeros(len(result.flat))])
    shift = {"flat_offset": json.dumps([float(v) for v in offset])}
    exact = np.column_stack([result.flat, np.zeros(len(result.flat))])
    add("flat_pattern", _mesh(flat, result.faces), "flat pattern", {"vertices_json": _json(exact), **shift})
    _add_flat_creases(add, result, flat, shift)
    for number, loop in enumerate(boundary_loops(result)):
        add("flat_boundary", _polyline(flat[loop]), "boundary outer" if number == 0 else "boundary hole", shift)
    model.Write(str(path), ARCHIVE_VERSION)
    return counts


def flat_offset(result):
    """The (dx, dy) shift that lays the flat pattern beside the folded model in +x, model units."""
    margin = 0.1 * result.diagonal
    dx = result.folded[:, 0].max() + margin - result.flat[:, 0].min()
    dy = result.folded[:, 1].min() - result.flat[:, 1].min()
    return np.array([dx, dy])


def _unit_system(units):
    system = getattr(rhino3dm.UnitSystem, str(units), None)
    if system is None or not isinstance(system, rhino3dm.UnitSystem):
        raise InputError(f"model units {units!r} are not a Rhino unit system; use e.g. Meters or Millimeters")
    return system


def _add_layer(model, name, colour):
    layer = rhino3dm.Layer()
    layer.Name = name
    layer.Color = colour
    return model.Layers.Add(layer)


def _add_design_curves(add, result):
    last = len(result.design_curves) - 1
    for index, curve in enumerate(result.design_curves):
        points = np.asarray(curve, dtype=float)
        if result.closed:
            points = np.vstack([points, points[:1]])
        role = "boundary" if index in (0, last) else "crease"
        add("design_creases", _polyline(points), f"design curve {index}", {"curve_index": str(index), "role": role})


def _add_rulings(add, result):
    for number, edge in enumerate(ruling_edges(result)):
        a, b = result.folded[result.edges[edge]]
        strings = {
            "edge_index": str(int(edge)),
            "fold_angle_deg": repr(float(result.fold_angle[edge])),
            "assignment": str(result.assignment[edge]),
        }
        add("rulings", rhino3dm.LineCurve(rhino3dm.Point3d(*a), rhino3dm.Point3d(*b)), f"ruling {number}", strings)


def _add_flat_creases(add, result, flat, shift):
    runs = crease_runs(result)
    run_index = {}
    for run in runs:
        number = run_index.setdefault(run.curve, 0)
        run_index[run.curve] = number + 1
        angles = fold_angle_summary(result, run.edges)
        strings = {
            "crease_index": str(run.curve),
            "assignment": run.assignment,
            "run_index": str(number),
            "fold_angle_deg": repr(angles["mean"]),
            "fold_angle_deg_min": repr(angles["min"]),
            "fold_angle_deg_max": repr(angles["max"]),
            "fold_angles_deg": json.dumps([float(a) for a in result.fold_angle[run.edges]]),
            **shift,
        }
        layer = "flat_mountain" if run.assignment == "M" else "flat_valley"
        add(layer, _polyline(flat[run.vertices]), f"crease {run.curve}", strings)


def _polyline(points):
    """A rhino3dm PolylineCurve through (k, 3) points."""
    return rhino3dm.PolylineCurve([rhino3dm.Point3d(*map(float, p)) for p in points])


def _mesh(points, faces):
    """A rhino3dm quad Mesh (float32 vertices) with normals."""
    mesh = rhino3dm.Mesh()
    for x, y, z in np.asarray(points, dtype=float):
        mesh.Vertices.Add(x, y, z)
    for face in np.asarray(faces, dtype=int):
        mesh.Faces.AddFace(*map(int, face))
    mesh.Normals.ComputeNormals()
    return mesh


def _json(points):
    """Exact float64 coordinates as JSON (Python floats round-trip through ``repr``)."""
    return json.dumps(np.asarray(points, dtype=float).tolist())
