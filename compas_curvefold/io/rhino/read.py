"""Input models as .3dm files: one target surface and the crease curves on it.

Reading follows the input contract (DESIGN.md §4 "Input .3dm"):

- The target surface is the single surface on the surface layer (default
  ``surface``): a NurbsSurface, any other surface class with a NURBS form, or a
  one-face Brep (Rhino saves surfaces as Breps).  Of a Brep its face's
  untrimmed surface is taken: trims are ignored, and when the face is flipped
  relative to its surface the u direction is reversed so that the normal is
  the one Rhino shows.  Without a surface layer in the file, the target is the
  only surface in the file.
- The creases are the curves on the crease layer (default ``creases``): any
  curve class with a NURBS form (NurbsCurve, PolylineCurve, ArcCurve,
  LineCurve, PolyCurve).  Without a crease layer, every curve in the file.
- Layer names match case-insensitively on a layer's name or its full path
  (``parent::child``).
- Everything else (points, point clouds, meshes, block instances and block
  definition geometry, extrusions, multi-face Breps, annotations) is skipped
  and listed in :attr:`ModelInput.found`.

The file is only ever opened for reading.  Before rhino3dm sees its bytes,
the 3dm header is checked and the archive's chunk structure is walked: the
top-level chunks must end exactly on the end-of-file mark, whose recorded
size must equal the file's size, and the number of object records in the
object table must match what rhino3dm reads.  A truncated or damaged file is
reported as such instead of being read as a model with objects missing.
"""

from __future__ import annotations

import math
import os
import signal
import stat
import struct
import threading
import time
from dataclasses import dataclass
from dataclasses import field
from typing import Dict
from typing import Iterator
from typing import List
from typing import Optional
from typing import Sequence
from typing import Set
from typing import Tuple

import numpy as np
import rhino3dm

from compas_curvefold.errors import InputError
from compas_curvefold.geometry.nurbs import NurbsCurveData
from compas_curvefold.geometry.nurbs import NurbsSurfaceData
from compas_curvefold.geometry.nurbs import reverse_u
from compas_curvefold.io.rhino.convert import curve_data
from compas_curvefold.io.rhino.convert import surface_data

#: The first 24 bytes of every .3dm file; 8 bytes of archive version follow.
MAGIC = b"3D Geometry File Format "


#: A crease whose control polygon is shorter than this fraction of the model's
#: bounding-box diagonal is degenerate (the polygon bounds the curve's length).
DEGENERATE_LENGTH = 1e-6

#: Largest .3dm file read, bytes: a bigger one is refused before it is read.
MAX_FILE_BYTES = 256 * 2**20

#: Range of model sizes (bounding-box diagonal, model units) the solvers' tolerances hold over.
SIZE_RANGE = (1e-6, 1e9)

#: Largest distance of a model from the origin, in model sizes: beyond it the coordinates lose the
#: precision the limits ask for (1e-10 of the size needs 1e6 x the 2.2e-16 of a double).
MAX_OFFSET = 1e6


_HEADER_SIZE = 32


_TCODE_SHORT = 0x80000000


_TCODE_OBJECT_TABLE = 0x10000013


_TCODE_OBJECT_RECORD = 0x20008070


_TCODE_ENDOFFILE = 0x00007FFF


_SURFACE = "surface"


_CREASE = "crease"


_SKIPPED = "skipped"


@dataclass
class ModelInput:
    """The target surface and the crease curves read from a .3dm file.

    Attributes
    ----------
    surface : NurbsSurfaceData
        Model units.
    curves : list of NurbsCurveData
        Model units, in the file's object order.
    curve_names : list of str
        One per curve: the object's name, or ``"<class> #<index>"`` with the
        object's index in the file.
    units : str
        rhino3dm UnitSystem name of the model units, e.g. ``"Meters"``, ``"Millimeters"``.
    unit_scale : float
        Metres per model unit (1.0 for unitless, custom or unset units).
    found : list of str
        One line per object in the file: index, class, layer, and whether it was
        used as the surface, as a crease, or skipped and why.
    path : str
    """

    surface: NurbsSurfaceData
    curves: List[NurbsCurveData]
    curve_names: List[str]
    units: str
    unit_scale: float
    found: List[str]
    path: str


@dataclass
class _Item:
    """One object of the file and what the reader made of it."""

    index: int
    kind: str
    layer_index: int
    layer: str
    name: str
    role: str
    note: str = ""
    data: object = None

    def line(self) -> str:
        use = f"crease '{self.name}'" if self.role == _CREASE else self.role
        return f"#{self.index} {self.kind} on layer '{self.layer}': {use}" + (f" ({self.note})" if self.note else "")


@dataclass
class _Survey:
    """Every object of a file, classified for the given layer names."""

    path: str
    version: int
    units: str
    unit_scale: float
    layers: List[str]
    surface_layer: str
    surface_layers: Set[int]
    crease_layer: str
    crease_layers: Set[int]
    items: List[_Item] = field(default_factory=list)

    def with_role(self, role: str) -> List[_Item]:
        return [item for item in self.items if item.role == role]


def read_model(path, surface_layer: str = "surface", crease_layer: str = "creases") -> ModelInput:
    """Read the target surface and the crease curves of a .3dm file.

    Parameters
    ----------
    path : str or os.PathLike
        The .3dm file; opened read-only.
    surface_layer, crease_layer : str
        Layer names (or full paths), matched case-insensitively.

    Returns
    -------
    ModelInput

    Raises
    ------
    InputError
        The file is missing, not a .3dm file, truncated or damaged; it holds no
        surface, or several without a surface layer to choose one; fewer than two
        creases; or a degenerate (zero-length) crease.
    """
    return _select(_survey(path, surface_layer, crease_layer))


def read_surface(path, surface_layer: str = "surface"):
    """Read only the target surface of a .3dm file (a crease pattern drawn elsewhere is flowed onto it).

    Returns
    -------
    surface : NurbsSurfaceData
    units : str
    found : list of str
        The surface found, as one line (curves in the file are not used).

    Raises
    ------
    InputError
        As :func:`read_model` for the surface.
    """
    survey = _survey(path, surface_layer, "creases")
    surface = _the_surface(survey)
    return surface.data, survey.units, [f"#{surface.index} {surface.kind} on layer '{surface.layer}': surface"]


def describe_model(path, surface_layer: str = "surface", crease_layer: str = "creases") -> str:
    """A listing of what a .3dm file holds and what :func:`read_model` makes of it.

    The listing has a header (archive version, units, layers, which layers are
    used), one line per object (as in :attr:`ModelInput.found`) and a last line
    giving either what is read or the problem that stops :func:`read_model`.

    Raises
    ------
    InputError
        The file itself cannot be read (missing, not a .3dm file, truncated or damaged).
    """
    survey = _survey(path, surface_layer, crease_layer)
    try:
        model = _select(survey)
        surface = survey.with_role(_SURFACE)[0]
        outcome = f"reads as: surface #{surface.index} {surface.kind} and {len(model.curves)} creases"
    except InputError as error:
        outcome = f"problem: {error}"
    lines = [
        f"{survey.path}: 3dm archive version {survey.version}, units {survey.units} "
        f"({survey.unit_scale:g} m per unit), {len(survey.items)} objects, layers: {', '.join(survey.layers)}",
        _layer_rule(survey.surface_layer, bool(survey.surface_layers), "the only surface in the file"),
        _layer_rule(survey.crease_layer, bool(survey.crease_layers), "every curve in the file"),
    ]
    lines += ["  " + item.line() for item in survey.items]
    lines.append(outcome)
    return "\n".join(lines)


def _layer_rule(layer: str, found: bool, otherwise: str) -> str:
    return f"layer '{layer}': " + ("found" if found else f"absent, so {otherwise} is used")


def _survey(path, surface_layer: str, crease_layer: str) -> _Survey:
    """Load the file and classify every object; raises only for file-level problems."""
    path = os.fspath(path)
    model, version = _load(path)
    units, unit_scale = _units(model)
    survey = _Survey(
        path=path,
        version=version,
        units=units,
        unit_scale=unit_scale,
        layers=[layer.FullPath for layer in model.Layers],
        surface_layer=surface_layer,
        surface_layers=_matching_layers(model, surface_layer),
        crease_layer=crease_layer,
        crease_layers=_matching_layers(model, crease_layer),
    )
    layer_paths = {layer.Index: layer.FullPath for layer in model.Layers}
    blocks = _block_names(model)
    for index, obj in enumerate(model.Objects):
        kind = type(obj.Geometry).__name__
        layer_index = obj.Attributes.LayerIndex
        item = _Item(
            index=index,
            kind=kind,
            layer_index=layer_index,
            layer=layer_paths.get(layer_index, f"#{layer_index}"),
            name=obj.Attributes.Name or f"{kind} #{index}",
            role=_SKIPPED,
        )
        category, item.note = _category(obj, blocks)
        if category is not None:
            _assign(item, category, obj.Geometry, survey)
        survey.items.append(item)
    return survey


def _assign(item: _Item, category: str, geometry, survey: _Survey) -> None:
    """Make ``item`` the surface or a crease, or skip it (off the chosen layer, or without a NURBS form)."""
    if category == _SURFACE:
        layers, layer_name, convert = survey.surface_layers, survey.surface_layer, _surface_data
    else:
        layers, layer_name, convert = survey.crease_layers, survey.crease_layer, _curve_data
    if layers and item.layer_index not in layers:
        item.note = f"not on layer '{layer_name}'"
        return
    data, note = convert(geometry)
    if data is None:
        item.note = note
        return
    item.role, item.data, item.note = category, data, note


def _category(obj, blocks: Dict[str, str]) -> Tuple[Optional[str], str]:
    """(``_SURFACE``, ``_CREASE`` or None, note): what an object could be used as, or why it is skipped."""
    geometry = obj.Geometry
    kind = type(geometry).__name__
    if obj.Attributes.IsInstanceDefinitionObject:
        block = blocks.get(str(obj.Attributes.Id), "?")
        return None, f"geometry inside block definition '{block}'"
    if isinstance(geometry, rhino3dm.InstanceReference):
        return None, "block instance; explode it in Rhino to use its geometry"
    if isinstance(geometry, rhino3dm.Extrusion):
        return None, "extrusions are not read; run ConvertExtrusion in Rhino to make a Brep"
    if isinstance(geometry, rhino3dm.Brep):
        faces = len(geometry.Faces)
        if faces != 1:
            return None, f"Brep with {faces} faces; only a one-face Brep is a surface"
        return _SURFACE, ""
    if isinstance(geometry, rhino3dm.Surface):
        return _SURFACE, ""
    if isinstance(geometry, rhino3dm.Curve):
        return _CREASE, ""
    return None, f"{kind} is neither a surface nor a curve"


def _surface_data(geometry) -> Tuple[Optional[NurbsSurfaceData], str]:
    """NURBS data of a surface or one-face Brep, or (None, why not)."""
    note = ""
    reversed_face = False
    if isinstance(geometry, rhino3dm.Brep):
        face = geometry.Faces[0]
        reversed_face = bool(face.OrientationIsReversed)
        geometry = face.UnderlyingSurface()
        note = "one-face Brep: its untrimmed surface, trims ignored"
        if reversed_face:
            note += "; face flipped, so u is reversed to keep Rhino's normal"
    nurbs = geometry if isinstance(geometry, rhino3dm.NurbsSurface) else _nurbs_form(geometry, "ToNurbsSurface")
    if nurbs is None:
        return None, "has no NURBS surface form"
    data = surface_data(nurbs)
    return (reverse_u(data) if reversed_face else data), note


def _curve_data(geometry) -> Tuple[Optional[NurbsCurveData], str]:
    """NURBS data of a curve, or (None, why not)."""
    nurbs = geometry if isinstance(geometry, rhino3dm.NurbsCurve) else _nurbs_form(geometry, "ToNurbsCurve")
    if nurbs is None:
        return None, "has no NURBS curve form"
    return curve_data(nurbs), ""


def _nurbs_form(geometry, method: str):
    """``geometry.<method>()``, or None when the geometry is missing or has no NURBS form."""
    convert = getattr(geometry, method, None)
    return convert() if convert is not None else None


def _matching_layers(model, name: str) -> Set[int]:
    """Indices of the layers whose name or full path equals ``name``, ignoring case."""
    wanted = name.casefold()
    return {layer.Index for layer in model.Layers if wanted in (layer.Name.casefold(), layer.FullPath.casefold())}


def _block_names(model) -> Dict[str, str]:
    """Block definition name by the id (str) of each object inside it."""
    return {str(uid): definition.Name for definition in model.InstanceDefinitions for uid in definition.GetObjectIds()}


def _units(model) -> Tuple[str, float]:
    """(UnitSystem name, metres per unit) of the model units."""
    system = model.Settings.ModelUnitSystem
    scale = rhino3dm.UnitSystem.UnitScale(system, rhino3dm.UnitSystem.Meters)
    return system.name, (scale if math.isfinite(scale) else 1.0)


def _select(survey: _Survey) -> ModelInput:
    """The ModelInput of a survey, or InputError naming what is missing or wrong."""
    surface = _the_surface(survey)
    creases = survey.with_role(_CREASE)
    if len(creases) < 2:
        where = f"on layer '{survey.crease_layer}'" if survey.crease_layers else "in the file"
        raise InputError(
            f"found {len(creases)} crease curve{'s' if len(creases) != 1 else ''} {where}; "
            f"draw at least two crease curves on a layer named '{survey.crease_layer}'"
        )
    _check_lengths(surface.data, creases, survey.units)
    return ModelInput(
        surface=surface.data,
        curves=[item.data for item in creases],
        curve_names=[item.name for item in creases],
        units=survey.units,
        unit_scale=survey.unit_scale,
        found=[item.line() for item in survey.items],
        path=survey.path,
    )


def _the_surface(survey: _Survey) -> _Item:
    surfaces = survey.with_role(_SURFACE)
    layer = survey.surface_layer
    if len(surfaces) == 1:
        return surfaces[0]
    if survey.surface_layers:
        if surfaces:
            raise InputError(
                f"layer '{layer}' holds {len(surfaces)} surfaces ({_indices(surfaces)}); "
                f"keep only the target surface on layer '{layer}'"
            )
        skipped = [item for item in survey.items if item.role == _SKIPPED and item.layer_index in survey.surface_layers]
        found = f" (skipped there: {'; '.join(item.kind + ': ' + item.note for item in skipped)})" if skipped else ""
        raise InputError(
            f"no surface on layer '{layer}'{found}; put the target surface on it as a NURBS surface or one-face Brep"
        )
    if surfaces:
        raise InputError(
            f"{len(surfaces)} surfaces in the file ({_indices(surfaces)}) and no layer named '{layer}'; "
            f"put the target surface on a layer named '{layer}'"
        )
    raise InputError(
        f"no surface in the file ({len(survey.items)} objects, none a surface or one-face Brep); "
        f"add the target surface on a layer named '{layer}'"
    )


def _indices(items: Sequence[_Item]) -> str:
    return ", ".join(f"#{item.index} {item.kind}" for item in items)


def _check_lengths(surface: NurbsSurfaceData, creases: Sequence[_Item], units: str) -> None:
    """Raise InputError for non-finite or out-of-range coordinates, or a crease that is a point or tiny."""
    for what, data in [("the target surface", surface)] + [(f"crease '{item.name}'", item.data) for item in creases]:
        values = np.concatenate([np.ravel(data.control_points), np.ravel(data.weights)]).astype(float)
        if not np.isfinite(values).all():
            raise InputError(f"{what} has infinite or undefined (NaN) control points or weights; redraw it")
    points = [np.asarray(surface.control_points, dtype=float).reshape(-1, 3)]
    points += [np.asarray(item.data.control_points, dtype=float) for item in creases]
    everything = np.concatenate(points)
    low, high = everything.min(axis=0), everything.max(axis=0)
    with np.errstate(over="ignore"):
        size = float(np.linalg.norm(high - low))
    offset = float(np.abs(0.5 * (low + high)).max())
    if not SIZE_RANGE[0] <= size <= SIZE_RANGE[1]:
        raise InputError(
            f"the model is {size:.3g} {units} across, outside the {SIZE_RANGE[0]:g} to {SIZE_RANGE[1]:g} {units} "
            f"curvefold's tolerances hold over; scale it (Rhino: Scale) or change the model units"
        )
    if offset > MAX_OFFSET * size:
        raise InputError(
            f"the model lies {offset:.3g} {units} from the origin but is only {size:.3g} {units} across, too far "
            f"for the precision the limits need; move it near the origin (Rhino: Move) and run again"
        )
    for item in creases:
        polygon = np.asarray(item.data.control_points, dtype=float)
        length = float(np.linalg.norm(np.diff(polygon, axis=0), axis=1).sum())
        if length == 0.0:
            raise InputError(
                f"crease '{item.name}' has zero length (all its control points coincide); delete or redraw it"
            )
        if length <= DEGENERATE_LENGTH * size:
            raise InputError(
                f"crease '{item.name}' is degenerate: {length:.3g} {units} long, {length / size:.1e} of the "
                f"model's size; delete or redraw it"
            )


def _load(path: str) -> Tuple[rhino3dm.File3dm, int]:
    """(File3dm, archive version) of a checked, complete .3dm file."""
    data = _read_bytes(path)
    version, records = _scan_archive(data, path)
    _check_read_time(data, path)
    model = rhino3dm.File3dm.FromByteArray(data)
    if model is None:
        raise InputError(
            f"rhino3dm {rhino3dm.__version__} cannot read {path} (archive version {version}, damaged or from a "
            f"newer Rhino); open it in Rhino and save it again"
        )
    read = len(model.Objects)
    if records is not None and read != records:
        raise InputError(
            f"{path} is damaged: rhino3dm read {read} of its {records} objects; open it in Rhino and save it again"
        )
    return model, version


#: Longest rhino3dm may take to read a file, seconds, plus this much per MiB (a damaged nested
#: chunk can make it spend minutes before it gives up).
READ_SECONDS = (10.0, 1.0)


def _check_read_time(data: bytes, path: str) -> None:
    """Raise InputError when rhino3dm does not finish reading ``data`` within :data:`READ_SECONDS`.

    The read is tried first in a forked child that is killed at the limit (POSIX, and only in a
    single-threaded process, where forking is safe); elsewhere nothing is checked.
    """
    if not hasattr(os, "fork") or threading.active_count() > 1:
        return
    limit = READ_SECONDS[0] + READ_SECONDS[1] * len(data) / 2**20
    child = os.fork()
    if child == 0:  # pragma: no cover - the child only reads and exits
        try:
            rhino3dm.File3dm.FromByteArray(data)
        finally:
            os._exit(0)
    stop = time.monotonic() + limit
    while os.waitpid(child, os.WNOHANG) == (0, 0):
        if time.monotonic() > stop:
            os.kill(child, signal.SIGKILL)
            os.waitpid(child, 0)
            raise InputError(
                f"rhino3dm did not finish reading {path} in {limit:.0f} s (a damaged section); open it in Rhino "
                f"and save it again"
            )
        time.sleep(0.01)


def _read_bytes(path: str) -> bytes:
    """The bytes of a regular file of at most :data:`MAX_FILE_BYTES` (a FIFO or device is refused unopened)."""
    if os.path.isdir(path):
        raise InputError(f"{path} is a folder, not a .3dm file; give the path of a .3dm file")
    try:
        status = os.stat(path)
        if not stat.S_ISREG(status.st_mode):
            raise InputError(f"{path} is not a regular file (a pipe, socket or device); give the path of a .3dm file")
        if status.st_size > MAX_FILE_BYTES:
            raise InputError(
                f"{path} is {status.st_size / 2**20:.0f} MiB, more than the {MAX_FILE_BYTES // 2**20} MiB curvefold "
                f"reads; save only the surface and creases into a new file (Rhino: Export Selected)"
            )
        with open(path, "rb") as stream:
            return stream.read(MAX_FILE_BYTES + 1)
    except FileNotFoundError:
        raise InputError(f"input file not found: {path}; check the path") from None
    except OSError as error:
        raise InputError(f"cannot read {path} ({error.strerror}); check that the file is readable") from None


def _scan_archive(data: bytes, path: str) -> Tuple[int, Optional[int]]:
    """(archive version, number of object records) of a .3dm file's bytes.

    The object record count is None for version 1 archives, whose structure is
    not walked.

    Raises
    ------
    InputError
        No 3dm header; or the chunks run past the end of the file, or do not end
        on an end-of-file mark recording the file's size.
    """
    if not data.startswith(MAGIC):
        raise InputError(
            f"{path} is not a Rhino .3dm file (it does not start with '{MAGIC.decode().strip()}'); "
            f"give a .3dm file saved by Rhino"
        )
    try:
        version = int(data[len(MAGIC) : _HEADER_SIZE].decode("ascii"))
    except (UnicodeDecodeError, ValueError):
        raise InputError(f"{path} has a damaged .3dm header (no archive version); save it again from Rhino") from None
    if version < 2:
        return version, None
    big = version >= 50
    records = None
    try:
        for typecode, start, end in _chunks(data, _HEADER_SIZE, len(data), big):
            if typecode == _TCODE_OBJECT_TABLE:
                records = sum(code == _TCODE_OBJECT_RECORD for code, _, _ in _chunks(data, start, end, big))
            elif typecode == _TCODE_ENDOFFILE:
                recorded = int.from_bytes(data[start:end], "little")
                if end == len(data) and recorded == len(data):
                    return version, records
                break
    except _Broken as broken:
        raise InputError(
            f"{path} is truncated or damaged (a section at byte {broken.position} runs past the end of the file, "
            f"{len(data)} bytes); save it again from Rhino, or copy it again"
        ) from None
    raise InputError(
        f"{path} is truncated or damaged (no end-of-file mark recording its {len(data)} bytes); save it again "
        f"from Rhino, or copy it again"
    )


class _Broken(Exception):
    """A chunk that runs past the end of its container."""

    def __init__(self, position: int):
        super().__init__(position)
        self.position = position


def _chunks(data: bytes, start: int, stop: int, big: bool) -> Iterator[Tuple[int, int, int]]:
    """(typecode, body start, body end) of the consecutive chunks in ``data[start:stop]``.

    A chunk is a 4-byte typecode and a length (8 bytes from archive version
    50 on, 4 before), then that many bytes of body; a short chunk
    (typecode bit 31 set) keeps a value in the length field and has no body.
    """
    header_format = "<Iq" if big else "<Ii"
    header = struct.calcsize(header_format)
    position = start
    while position < stop:
        if position + header > stop:
            raise _Broken(position)
        typecode, value = struct.unpack_from(header_format, data, position)
        body = position + header
        end = body if typecode & _TCODE_SHORT else body + value
        if end < body or end > stop:
            raise _Broken(position)
        yield typecode, body, end
        position = end
