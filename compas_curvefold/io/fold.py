"""FOLD 1.2 files of a result: the flat crease pattern with its folded form.

Layout (DESIGN.md §4, "Output folder"):

* frame 0 (the top level) is the crease pattern: ``frame_classes
  ["creasePattern"]``, 2D ``vertices_coords``, ``faces_vertices``
  (counter-clockwise), ``edges_vertices``, ``edges_assignment`` (B, M, V; F for
  an exactly flat edge), ``edges_foldAngle`` (degrees, positive = valley) and
  the custom ``edges_curvefold:kind`` (boundary, crease, ruling) and
  ``edges_curvefold:curve`` (design curve index, -1 for none);
* ``file_frames[0]`` is the folded form: ``frame_classes ["foldedForm"]``,
  ``frame_parent 0``, ``frame_inherit true`` and 3D ``vertices_coords``;
* top-level custom keys ``curvefold:design_curves`` (3D polylines),
  ``curvefold:surface`` (the target surface as NURBS data: degrees, control
  points, weights, knots; null without one),
  ``curvefold:closed``, ``curvefold:mode``, ``curvefold:units`` (the model
  units' name) and ``curvefold:report``.

Floats are written at full precision (``repr``), so a file reads back to the
same arrays bit for bit.
"""

import json
import os
import stat
import uuid
from typing import Any
from typing import Dict
from typing import List
from typing import Tuple

import numpy as np

from compas_curvefold import __version__
from compas_curvefold._json import json_ready
from compas_curvefold._types import PathLike
from compas_curvefold.errors import InputError
from compas_curvefold.geometry.nurbs import NurbsSurfaceData
from compas_curvefold.geometry.surfaces import NurbsTargetSurface
from compas_curvefold.mesh.topology import edge_faces_for
from compas_curvefold.mesh.topology import edges_from_faces
from compas_curvefold.metrics.harness import measure
from compas_curvefold.metrics.harness import untouched_baseline
from compas_curvefold.metrics.limits import LIMITS
from compas_curvefold.metrics.limits import check_limits
from compas_curvefold.metrics.measures import assign_mountain_valley
from compas_curvefold.metrics.measures import fold_angles
from compas_curvefold.pipeline.fold import FoldResult

FILE_SPEC = 1.2


# rhino3dm UnitSystem names -> FOLD frame_unit.
FOLD_UNITS = {
    "Meters": "m",
    "Centimeters": "cm",
    "Millimeters": "mm",
    "Microns": "um",
    "Nanometers": "nm",
    "Inches": "in",
    "Points": "pt",
}


CREASE_PATTERN_ATTRIBUTES = ["2D", "manifold", "orientable", "nonSelfIntersecting", "noCuts", "noJoins"]


FOLDED_FORM_ATTRIBUTES = ["3D", "manifold", "orientable", "noCuts", "noJoins"]


# Edge kind of a foreign file's edge, from its assignment.
_KIND_OF_ASSIGNMENT = {"B": "boundary", "M": "crease", "V": "crease"}


_FIX = "give a FOLD file with a crease pattern and a foldedForm frame, such as pattern.fold from curvefold run"


def _surface_from_document(document, path):
    """The target surface stored under ``curvefold:surface``, or None."""
    stored = document.get("curvefold:surface")
    if stored is None:
        return None
    try:
        return NurbsTargetSurface(NurbsSurfaceData.from_data(stored), name="surface")
    except InputError as error:
        raise InputError(f"{path!r}: curvefold:surface: {error}") from None


def fold_document(result, creator=f"compas_curvefold {__version__}"):
    """The FOLD document of a result, as a JSON-ready dict (module docstring).

    Parameters
    ----------
    result : compas_curvefold.pipeline.fold.FoldResult
        The result.
    creator : str
        ``file_creator``.

    Returns
    -------
    dict
    """
    flat = np.asarray(result.flat, dtype=float)
    return {
        "file_spec": FILE_SPEC,
        "file_creator": creator,
        "file_classes": ["singleModel"],
        "frame_classes": ["creasePattern"],
        "frame_attributes": CREASE_PATTERN_ATTRIBUTES if flat.shape[1] == 2 else ["3D"] + CREASE_PATTERN_ATTRIBUTES[1:],
        "frame_unit": FOLD_UNITS.get(result.units, "unit"),
        "vertices_coords": flat.tolist(),
        "faces_vertices": np.asarray(result.faces, dtype=np.int64).tolist(),
        "edges_vertices": np.asarray(result.edges, dtype=np.int64).tolist(),
        "edges_assignment": [str(a) for a in result.assignment],
        "edges_foldAngle": np.asarray(result.fold_angle, dtype=float).tolist(),
        "edges_curvefold:kind": [str(k) for k in result.edge_kind],
        "edges_curvefold:curve": np.asarray(result.edge_curve, dtype=np.int64).tolist(),
        "file_frames": [
            {
                "frame_classes": ["foldedForm"],
                "frame_attributes": FOLDED_FORM_ATTRIBUTES,
                "frame_parent": 0,
                "frame_inherit": True,
                "vertices_coords": np.asarray(result.folded, dtype=float).tolist(),
            }
        ],
        "curvefold:design_curves": [np.asarray(curve, dtype=float).tolist() for curve in result.design_curves],
        "curvefold:surface": None if result.surface is None else result.surface.to_nurbs().to_data(),
        "curvefold:closed": bool(result.closed),
        "curvefold:mode": json_ready(result.report.get("mode")),
        "curvefold:units": str(result.units),
        "curvefold:report": json_ready(result.report),
    }


def write_fold(path, result, creator=f"compas_curvefold {__version__}"):
    """Write a result as a FOLD 1.2 file, atomically (a temporary file in the same folder, then a rename).

    Parameters
    ----------
    path : str or os.PathLike
        The ``.fold`` file to write; its folder must exist.
    result : compas_curvefold.pipeline.fold.FoldResult
        The result.
    creator : str
        ``file_creator``.

    Raises
    ------
    ValueError
        When a coordinate or angle is NaN or infinite (nothing is written).
    """
    text = json.dumps(fold_document(result, creator), allow_nan=False)
    path = os.fspath(path)
    folder, name = os.path.split(os.path.abspath(path))
    temporary = os.path.join(folder, f".{name}.{uuid.uuid4().hex}.tmp")
    try:
        with open(temporary, "x", encoding="utf-8") as stream:
            stream.write(text)
        os.replace(temporary, path)
    finally:
        if os.path.exists(temporary):
            os.remove(temporary)


MAX_FOLD_BYTES = 256 * 2**20
"""Largest FOLD file read, bytes."""

MAX_DEPTH = 32
"""Deepest nesting of lists and objects in a FOLD file (a result's is 4)."""

MAX_COORDINATE = 1e12
"""Largest absolute coordinate read, in the file's units (beyond it the measures overflow)."""


def _depth(value, limit):
    """Nesting depth of a JSON value, counted without recursion, stopping past ``limit``."""
    deepest, stack = 0, [(value, 1)]
    while stack:
        value, depth = stack.pop()
        if isinstance(value, (list, dict)):
            deepest = max(deepest, depth)
            if deepest > limit:
                return deepest
            stack.extend((item, depth + 1) for item in (value.values() if isinstance(value, dict) else value))
    return deepest


def _load_document(path):
    """The top-level JSON object of a regular file of at most :data:`MAX_FOLD_BYTES`, or InputError."""
    try:
        status = os.stat(path)
        if not stat.S_ISREG(status.st_mode):
            raise InputError(f"cannot read {os.fspath(path)!r} (not a regular file: a folder, pipe or device); {_FIX}")
        if status.st_size > MAX_FOLD_BYTES:
            raise InputError(f"{os.fspath(path)!r} is larger than {MAX_FOLD_BYTES // 2**20} MiB; {_FIX}")
        with open(path, encoding="utf-8") as stream:
            document = json.load(stream)
    except OSError as error:
        raise InputError(f"cannot read {os.fspath(path)!r} ({error.strerror or error}); {_FIX}") from None
    except RecursionError:
        raise InputError(f"{os.fspath(path)!r} nests lists or objects too deeply; {_FIX}") from None
    except (UnicodeDecodeError, ValueError) as error:
        reason = str(error)[:120]
        raise InputError(f"{os.fspath(path)!r} is not JSON ({reason}); {_FIX}") from None
    if _depth(document, MAX_DEPTH) > MAX_DEPTH:
        raise InputError(f"{os.fspath(path)!r} nests lists or objects deeper than {MAX_DEPTH}; {_FIX}")
    if not isinstance(document, dict):
        raise InputError(f"{os.fspath(path)!r} is JSON but not a FOLD object; {_FIX}")
    return document


def _frames(document, path):
    """Frame 0 and the ``file_frames``, with inherited keys resolved."""
    extra = document.get("file_frames", [])
    if not isinstance(extra, list) or not all(isinstance(frame, dict) for frame in extra):
        raise InputError(f"{path!r}: file_frames is not a list of frames; {_FIX}")
    frames = [{key: value for key, value in document.items() if key != "file_frames"}]
    for frame in extra:
        parent = frame.get("frame_parent", 0)
        merged = {}
        if frame.get("frame_inherit"):
            if not isinstance(parent, int) or not 0 <= parent < len(frames):
                raise InputError(f"{path!r}: a frame inherits from missing frame {parent!r}; {_FIX}")
            merged = {key: value for key, value in frames[parent].items() if not key.startswith(("file_", "frame_"))}
        merged.update(frame)
        frames.append(merged)
    return frames


def _pick_frames(frames, path):
    """The crease-pattern frame and the folded-form frame."""
    for frame in frames:
        classes = frame.get("frame_classes", [])
        if not isinstance(classes, list) or not all(isinstance(c, str) for c in classes):
            raise InputError(f"{path!r}: frame_classes is not a list of names; {_FIX}")
    folded = [frame for frame in frames if "foldedForm" in frame.get("frame_classes", [])]
    flat = [frame for frame in frames if "creasePattern" in frame.get("frame_classes", [])]
    flat = flat or [frame for frame in frames if "foldedForm" not in frame.get("frame_classes", [])]
    if not folded:
        raise InputError(f"{path!r} has no foldedForm frame; {_FIX}")
    if not flat:
        raise InputError(f"{path!r} has no creasePattern frame; {_FIX}")
    return flat[0], folded[0]


def _numbers(frame, key, path, columns):
    """A key's value as an ``(m, c)`` float array with ``c`` one of ``columns``."""
    if key not in frame:
        raise InputError(f"{path!r} has no {key}; {_FIX}")
    try:
        array = np.asarray(frame[key], dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"{path!r}: {key} is not a regular array of numbers; {_FIX}") from None
    if array.ndim != 2 or array.shape[1] not in columns or not np.isfinite(array).all():
        raise InputError(f"{path!r}: {key} is not a list of {' or '.join(map(str, columns))}-number rows; {_FIX}")
    if np.abs(array).max(initial=0.0) > MAX_COORDINATE:
        raise InputError(f"{path!r}: {key} holds numbers beyond {MAX_COORDINATE:g}; {_FIX}")
    return array


def _indices(frame, key, path, count, columns):
    """A key's value as an int array of vertex indices, checked for range and integrality."""
    array = _numbers(frame, key, path, columns)
    if not np.all(array == np.round(array)) or array.min(initial=0) < 0 or array.max(initial=0) >= count:
        raise InputError(f"{path!r}: {key} holds indices that are not vertices 0..{count - 1}; {_FIX}")
    return array.astype(np.int64)


def _faces(frame, path, count):
    """``faces_vertices`` as an ``(f, k)`` int array (all faces of one size)."""
    faces = frame.get("faces_vertices")
    if not isinstance(faces, list) or not faces:
        raise InputError(f"{path!r} has no faces_vertices; {_FIX}")
    sizes = {len(face) if isinstance(face, list) else -1 for face in faces}
    if len(sizes) != 1 or min(sizes) < 3:
        raise InputError(
            f"{path!r}: faces_vertices mixes faces of different sizes; give all-quad or all-triangle faces"
        )
    return _indices(frame, "faces_vertices", path, count, (min(sizes),))


def _per_edge(frame, key, path, count, dtype):
    """A per-edge list of length ``count`` as an array of ``dtype``, or None when the key is absent."""
    if key not in frame:
        return None
    values = frame[key]
    if not isinstance(values, list) or len(values) != count:
        raise InputError(f"{path!r}: {key} does not have one entry per edge ({count}); {_FIX}")
    if dtype is str and not all(isinstance(value, str) for value in values):
        raise InputError(f"{path!r}: {key} holds entries that are not text; {_FIX}")
    try:
        array = np.asarray(values, dtype=dtype)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"{path!r}: {key} holds entries of the wrong type; {_FIX}") from None
    if array.ndim != 1 or (dtype is float and not np.isfinite(array).all()):
        raise InputError(f"{path!r}: {key} holds entries of the wrong type; {_FIX}")
    return array


def _edge_data(frame, path, folded, faces, edges):
    """Fold angles, assignments, kinds and curve indices of the edges, with defaults for absent keys."""
    count = len(edges)
    angle = _per_edge(frame, "edges_foldAngle", path, count, float)
    assignment = _per_edge(frame, "edges_assignment", path, count, str)
    kind = _per_edge(frame, "edges_curvefold:kind", path, count, str)
    curve = _per_edge(frame, "edges_curvefold:curve", path, count, np.int64)
    if angle is None or assignment is None:
        edge_faces = edge_faces_for(faces, edges)
        if angle is None:
            angle = fold_angles(folded, faces, edges, edge_faces)
        if assignment is None:
            assignment = assign_mountain_valley(angle, np.where(np.all(edge_faces >= 0, axis=1), "crease", "boundary"))
    if kind is None:
        kind = np.asarray([_KIND_OF_ASSIGNMENT.get(a, "ruling") for a in assignment])
    if curve is None:
        curve = np.full(count, -1, dtype=np.int64)
    return angle, assignment, kind, curve


def _check_edges_cover_faces(faces, edges, path):
    """InputError unless ``edges`` lists every edge of the faces once, and no other."""
    known, _ = edges_from_faces(faces)
    keys = {tuple(edge) for edge in np.sort(known, axis=1).tolist()}
    listed = [tuple(edge) for edge in np.sort(edges, axis=1).tolist()]
    if len(listed) != len(keys) or set(listed) != keys:
        raise InputError(
            f"{path!r}: edges_vertices lists {len(listed)} edges ({len(set(listed))} distinct) but the faces have "
            f"{len(keys)}; give every edge of the faces once; {_FIX}"
        )


def _flag(document, key, path):
    """A true/false key (default false); the text "false" is not true."""
    value = document.get(key, False)
    if not isinstance(value, bool):
        raise InputError(f"{path!r}: {key} is {str(value)[:40]!r}, not true or false; {_FIX}")
    return value


def _mode(document, path):
    """``curvefold:mode`` (default ``"kangaroo"``), one of the modes with limits."""
    mode = document.get("curvefold:mode") or "kangaroo"
    if not isinstance(mode, str) or mode not in LIMITS:
        raise InputError(f"{path!r}: unknown mode {str(mode)[:40]!r}; give one of {', '.join(sorted(LIMITS))}")
    return mode


def _result_from_document(document, path):
    """A FoldResult from a FOLD document (module docstring; defaults for foreign files)."""
    flat_frame, folded_frame = _pick_frames(_frames(document, path), path)
    flat = _numbers(flat_frame, "vertices_coords", path, (2, 3))
    folded = _numbers(folded_frame, "vertices_coords", path, (2, 3))
    if len(folded) != len(flat):
        raise InputError(
            f"{path!r}: the folded form has {len(folded)} vertices, the crease pattern {len(flat)}; {_FIX}"
        )
    if folded.shape[1] == 2:
        folded = np.column_stack([folded, np.zeros(len(folded))])
    faces = _faces(flat_frame, path, len(flat))
    edges = _indices(flat_frame, "edges_vertices", path, len(flat), (2,))
    _check_edges_cover_faces(faces, edges, path)
    angle, assignment, kind, curve = _edge_data(flat_frame, path, folded, faces, edges)
    curves = document.get("curvefold:design_curves", [])
    if not isinstance(curves, list):
        raise InputError(f"{path!r}: curvefold:design_curves is not a list of polylines; {_FIX}")
    report = document.get("curvefold:report") or {}
    units = document.get("curvefold:units")
    if units is None:
        units = {unit: name for name, unit in FOLD_UNITS.items()}.get(flat_frame.get("frame_unit"), "None")
    return FoldResult(
        folded=folded,
        flat=flat,
        faces=faces,
        edges=edges,
        edge_kind=kind,
        fold_angle=angle,
        assignment=assignment,
        edge_curve=curve,
        design_curves=[_numbers({"curve": c}, "curve", path, (3,)) for c in curves],
        closed=_flag(document, "curvefold:closed", path),
        units=str(units),
        report=dict(report) if isinstance(report, dict) else {},
        surface=_surface_from_document(document, path),
    )


def read_fold(path: PathLike) -> FoldResult:
    """Read a FOLD file into a FoldResult.

    Files from other tools need a crease-pattern frame (2D or 3D
    ``vertices_coords``, ``faces_vertices`` of one size, ``edges_vertices``)
    and a ``foldedForm`` frame. Missing keys get defaults: fold angles
    measured on the folded form, assignments from their signs (``B`` on edges
    with one face), kinds from assignments (B boundary, M/V crease, others
    ruling), ``edge_curve`` -1, no design curves, units from ``frame_unit``.

    Parameters
    ----------
    path : str or os.PathLike
        The ``.fold`` file.

    Returns
    -------
    compas_curvefold.pipeline.fold.FoldResult

    Raises
    ------
    InputError
        When the file is missing, unreadable, not JSON or lacks required keys.
    """
    return _result_from_document(_load_document(path), os.fspath(path))


def validate_fold(path: PathLike) -> Tuple[Dict[str, Any], List[str]]:
    """Re-measure a FOLD file from its contents alone and judge it against the limits of its mode.

    The baseline of ``planarity_gain`` is the untouched strip mesh rebuilt
    from the stored design curves
    (:func:`compas_curvefold.metrics.untouched_baseline`).

    Parameters
    ----------
    path : str or os.PathLike
        The ``.fold`` file.

    Returns
    -------
    report : dict
        ``mode`` (``curvefold:mode``, default ``"kangaroo"``) and the figures of
        :func:`compas_curvefold.metrics.measure`.
    failures : list of str
        The figures that fail the mode's limits, as lines.

    Raises
    ------
    InputError
        As :func:`read_fold`, or for an unknown mode.
    """
    document = _load_document(path)
    mode = _mode(document, os.fspath(path))
    result = _result_from_document(document, os.fspath(path))
    report = {"mode": mode}
    report.update(measure(result, untouched_baseline(result)))
    failures = check_limits(report, mode)
    if not result.design_curves:
        failures.append("cannot judge fidelity: no design curves (curvefold:design_curves is missing or empty)")
    return report, failures
