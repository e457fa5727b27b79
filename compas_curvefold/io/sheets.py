"""Split a flat pattern that is larger than one sheet into numbered pieces with glue tabs.

The pattern is cut only along rulings: a *ruling column* is the row of quads
between two neighbouring rulings across all strips (one quad per strip), and
every piece is a run of whole, consecutive columns.  Cuts therefore follow the
zig-zag of ruling edges from one boundary curve to the other and never cross
a crease.  Columns are taken greedily: a piece grows while it, with its glue
tabs, still fits the sheet inside a margin, turned to whatever angle fits best
(upright or a quarter turn first, when one of those fits).

Each cut between piece P and the next piece Q carries one trapezoidal glue tab
per ruling edge, on P's side (so it lies under Q once glued), and the same
label on both sides: cut ``A`` has labels ``A1``, ``A2``, ... one per strip,
written on P's tab and on Q at the same spot of the pattern.  A tab folds
back along its base, a mountain fold seen from the front, so tab folds go with
the mountain scores.  Ring (closed) patterns that do not fit whole are cut at
every piece boundary, including the one where the ring closes.

Coordinates of a :class:`SheetPiece` are sheet millimetres, origin at the
sheet's lower-left corner, y up; polylines are ``(k, 2)`` arrays, closed ones
repeating their first point.
"""

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from dataclasses import field
from pathlib import Path
from typing import Dict
from typing import List
from typing import Tuple

import numpy as np
from ezdxf.enums import TextEntityAlignment
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import ConvexHull

from compas_curvefold.errors import InputError
from compas_curvefold.io.drawing import boundary_loops
from compas_curvefold.io.drawing import chain_edges
from compas_curvefold.io.drawing import crease_runs
from compas_curvefold.io.drawing import face_edges
from compas_curvefold.io.drawing import mm_per_unit
from compas_curvefold.io.dxf import LAYERS
from compas_curvefold.io.dxf import add_notes
from compas_curvefold.io.dxf import new_document
from compas_curvefold.io.svg import add_poly
from compas_curvefold.io.svg import save_svg
from compas_curvefold.io.svg import svg_document

MARGIN_MM = 5.0


MIN_LABEL_MM = 2.5


SAMPLED_ANGLES = np.radians(np.arange(0.0, 180.0, 1.0))


SHEET_GAP = 0.1


SHEET_LAYERS = {
    **{name: LAYERS[name] for name in ("CUT", "SCORE_MOUNTAIN", "SCORE_VALLEY", "RULINGS")},
    "LABELS": {"color": 3, "linetype": "Continuous"},
    "FRAME": {"color": 8, "linetype": "Continuous"},
}


SVG_STYLE = {
    "frame": {"stroke": "#999999", "stroke-width": "0.2"},
    "rulings": {"stroke": "#c8c8c8", "stroke-width": "0.15"},
    "valley": {"stroke": "#0044d4", "stroke-width": "0.3", "stroke-dasharray": "3 1.5"},
    "mountain": {"stroke": "#d40000", "stroke-width": "0.3", "stroke-dasharray": "4 1 0.5 1"},
    "cut": {"stroke": "#000000", "stroke-width": "0.3"},
}


Key = Tuple[int, int]


@dataclass
class Tab:
    """The glue tab on one cut edge, pattern millimetres.

    Attributes
    ----------
    ends : (2,) int
        The edge's vertices a, b.
    polygon : (4, 2) float
        a, the two outer corners, b.
    label_first, label_second : (2,) float
        Where the label goes on the piece that owns the tab, and on the other one.
    """

    ends: np.ndarray
    polygon: np.ndarray
    label_first: np.ndarray
    label_second: np.ndarray


@dataclass
class SheetPiece:
    """One piece of a split pattern, placed on its own sheet.

    Attributes
    ----------
    number : int
        1, 2, ... in order along the pattern.
    sheet_size_mm : (float, float)
    scale : float
    columns : (c,) int
        Positions of the piece's ruling columns along the pattern (0 = the first column).
    faces : (f,) int
        The result's faces in the piece.
    rotation_deg : float
        Placement: sheet point = R(rotation) @ pattern point (mm) + offset.
    offset_mm : (2,) float
    cut : list of (k, 2) float
        Closed cut loops, glue tabs included.
    mountain, valley : list of (k, 2) float
        Score polylines, one per crease run inside the piece.
    tab_folds : list of (2, 2) float
        Base line of every glue tab (scored with the mountains).
    rulings : list of (2, 2) float
    labels : list of (str, (2,) float, float)
        Text, position and text angle in degrees.
    label_height_mm : float
    cuts : list of str
        Names of the cuts along this piece's sides.
    """

    number: int
    sheet_size_mm: Tuple[float, float]
    scale: float
    columns: np.ndarray
    faces: np.ndarray
    rotation_deg: float
    offset_mm: np.ndarray
    cut: List[np.ndarray] = field(default_factory=list)
    mountain: List[np.ndarray] = field(default_factory=list)
    valley: List[np.ndarray] = field(default_factory=list)
    tab_folds: List[np.ndarray] = field(default_factory=list)
    rulings: List[np.ndarray] = field(default_factory=list)
    labels: List[tuple] = field(default_factory=list)
    label_height_mm: float = MIN_LABEL_MM
    cuts: List[str] = field(default_factory=list)

    def place(self, points_mm):
        """Pattern millimetres (k, 2) to this sheet's millimetres (k, 2)."""
        return np.asarray(points_mm, dtype=float) @ _rotation(np.radians(self.rotation_deg)).T + self.offset_mm


@dataclass
class _Columns:
    """Ruling columns: the column of every face, the columns' order, their vertices and the cuts between them."""

    of_face: np.ndarray
    order: np.ndarray
    closed: bool
    vertices: Dict[int, np.ndarray]
    cuts: Dict[Key, np.ndarray]

    def right_cut(self, stop):
        """The cut after order position ``stop - 1``; at the end the ring's closing cut, or None when open."""
        if stop < len(self.order):
            return _key(self.order[stop - 1], self.order[stop])
        if self.closed and len(self.order) > 1:
            return _key(self.order[-1], self.order[0])
        return None


def split_into_sheets(result, sheet_size_mm=(600, 400), scale=1.0, tab_width_mm=8, margin_mm=MARGIN_MM):
    """Split the flat pattern into pieces that each fit one sheet.

    Parameters
    ----------
    result : FoldResult
    sheet_size_mm : (float, float)
        Sheet width and height, millimetres.
    scale : float
        Model scale (``1 / 20`` for a 1:20 model).
    tab_width_mm : float
        Depth of the glue tabs, millimetres (0 for none).
    margin_mm : float
        Free border kept on every side of the sheet.

    Returns
    -------
    list of SheetPiece
        A single piece when the whole pattern fits.

    Raises
    ------
    InputError
        When one ruling column alone does not fit a sheet (the message names
        the smallest sheet of the same proportions that takes it), or for
        sizes that are not positive.
    """
    sheet = _check_sizes(sheet_size_mm, tab_width_mm, margin_mm)
    usable = sheet - 2 * margin_mm
    points = result.flat * mm_per_unit(result, scale)
    sides = face_edges(result)
    edge_faces = _edge_faces(sides, len(result.edges))
    columns = _ruling_columns(result, sides, edge_faces)
    tabs = {key: _tabs(result, points, edge_faces, columns, key, tab_width_mm) for key in columns.cuts}
    ranges = _plan(points, columns, tabs, usable, margin_mm, scale)
    cuts = [columns.right_cut(stop) if len(ranges) > 1 else None for _, stop in ranges]
    names = {key: _letters(i) for i, key in enumerate(key for key in cuts if key is not None)}
    pieces = []
    for number, (start, stop) in enumerate(ranges, start=1):
        left = cuts[number - 2] if number > 1 or columns.closed else None
        sides_of_piece = (left, cuts[number - 1])
        piece = _piece(number, (start, stop), sides_of_piece, names, result, points, sides, columns, tabs)
        _place(piece, sheet, usable, scale, tab_width_mm)
        pieces.append(piece)
    return pieces


def sheets_summary(pieces):
    """What the report says about the sheets: count, sheet size, scale and the pieces.

    Returns
    -------
    dict
        ``sheets``, ``sheet_size_mm``, ``scale``, ``pieces`` (one dict per piece:
        ``number``, ``columns`` (first, last), ``faces``, ``size_mm``,
        ``rotation_deg``, ``cuts``).
    """
    first = pieces[0]
    return {
        "sheets": len(pieces),
        "sheet_size_mm": [float(v) for v in first.sheet_size_mm],
        "scale": float(first.scale),
        "pieces": [
            {
                "number": piece.number,
                "columns": [int(piece.columns[0]), int(piece.columns[-1])],
                "faces": int(len(piece.faces)),
                "size_mm": [float(v) for v in np.ptp(np.vstack(piece.cut), axis=0)],
                "rotation_deg": float(piece.rotation_deg),
                "cuts": list(piece.cuts),
            }
            for piece in pieces
        ],
    }


def write_sheets_svg(directory, pieces):
    """One SVG per piece, ``sheet_01.svg``, ..., each the size of the sheet in mm.

    Cut lines are solid black, mountain scores and tab folds red dash-dot,
    valley scores blue dashed, rulings pale grey, labels black text; a legend
    line sits in the bottom margin.  (These are print and plot sheets, not
    Origami Simulator files: see ``pattern.svg`` for that.)

    Returns
    -------
    list of pathlib.Path
    """
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    for piece in pieces:
        width, height = piece.sheet_size_mm
        root = svg_document(width, height, f"Sheet {piece.number} of {len(pieces)}")
        frame = np.array([[0, 0], [width, 0], [width, height], [0, height], [0, 0]], dtype=float)
        layers = {
            "frame": [frame],
            "rulings": piece.rulings,
            "valley": piece.valley,
            "mountain": piece.mountain + piece.tab_folds,
            "cut": piece.cut,
        }
        for name, polylines in layers.items():
            _svg_group(root, name, [_flip(p, height) for p in polylines])
        _svg_labels(root, piece, height)
        legend = ET.SubElement(
            root, "text", {"x": "3", "y": f"{height - 1.5:g}", "font-size": "2.5", "font-family": "sans-serif"}
        )
        legend.text = _legend(piece, f"Sheet {piece.number} of {len(pieces)}")
        path = directory / f"sheet_{piece.number:02d}.svg"
        save_svg(root, path)
        paths.append(path)
    return paths


def write_sheets_dxf(path, pieces):
    """All pieces in one DXF (mm), sheet k on layers ``SHEET_k_CUT``, ``SHEET_k_SCORE_MOUNTAIN``, ...

    Sheets are laid side by side in +x with a gap of a tenth of the sheet
    width; each has a ``SHEET_k_FRAME`` rectangle (not plotted), its labels on
    ``SHEET_k_LABELS`` and its rulings on ``SHEET_k_RULINGS`` (off, not cut).
    A legend on ``NOTES`` names the layers.

    Returns
    -------
    dict of str -> int
        Entities per layer.
    """
    layers = {"NOTES": {"color": 8, "linetype": "Continuous"}}
    for piece in pieces:
        layers.update({f"SHEET_{piece.number}_{name}": style for name, style in SHEET_LAYERS.items()})
    doc = new_document(layers)
    msp = doc.modelspace()
    counts = dict.fromkeys(layers, 0)
    width, height = pieces[0].sheet_size_mm
    for piece in pieces:
        shift = np.array([(piece.number - 1) * (1 + SHEET_GAP) * width, 0.0])
        prefix = f"SHEET_{piece.number}_"
        frame = np.array([[0, 0], [width, 0], [width, height], [0, height], [0, 0]], dtype=float)
        groups = {
            "FRAME": [frame],
            "CUT": piece.cut,
            "SCORE_MOUNTAIN": piece.mountain + piece.tab_folds,
            "SCORE_VALLEY": piece.valley,
            "RULINGS": piece.rulings,
        }
        for name, polylines in groups.items():
            for polyline in polylines:
                _dxf_polyline(msp, polyline + shift, prefix + name)
                counts[prefix + name] += 1
        for text, position, angle in piece.labels:
            attributes = {"layer": prefix + "LABELS", "height": piece.label_height_mm, "rotation": angle}
            entity = msp.add_text(text, dxfattribs=attributes)
            entity.set_placement(tuple(position + shift), align=TextEntityAlignment.MIDDLE_CENTER)
            counts[prefix + "LABELS"] += 1
    lines = [_legend(pieces[0], f"{len(pieces)} sheets"), "Sheet k is on layers SHEET_k_*, from left to right."]
    add_notes(msp, lines, (0.0, 0.0), width, "NOTES")
    counts["NOTES"] += 1
    doc.saveas(str(path))
    return counts


def _check_sizes(sheet_size_mm, tab_width_mm, margin_mm):
    sheet = np.asarray(sheet_size_mm, dtype=float).reshape(-1)
    if sheet.shape != (2,) or not np.all(np.isfinite(sheet)) or np.any(sheet <= 2 * margin_mm):
        raise InputError(
            f"sheet size {sheet_size_mm!r} is not a width and height in mm larger than twice the "
            f"{margin_mm:g} mm margin; pass e.g. 600x400"
        )
    if not np.isfinite(tab_width_mm) or tab_width_mm < 0:
        raise InputError(f"glue tab width {tab_width_mm!r} is negative; pass a width in mm, or 0 for no tabs")
    return sheet


def _edge_faces(sides, count):
    """The (up to) two faces on every edge, (e, 2) int, -1 where there is none."""
    faces = np.repeat(np.arange(len(sides)), sides.shape[1])
    edges = sides.ravel()
    order = np.argsort(edges, kind="stable")
    edges, faces = edges[order], faces[order]
    first = np.ones(len(edges), dtype=bool)
    first[1:] = edges[1:] != edges[:-1]
    table = np.full((count, 2), -1)
    table[edges[first], 0] = faces[first]
    table[edges[~first], 1] = faces[~first]
    return table


def _ruling_columns(result, sides, edge_faces):
    """Group faces into ruling columns and order the columns along the pattern."""
    shared = np.flatnonzero(edge_faces[:, 1] >= 0)
    along = shared[result.edge_curve[shared] >= 0]
    a, b = edge_faces[along].T
    graph = coo_matrix((np.ones(len(along)), (a, b)), shape=(len(sides), len(sides)))
    count, of_face = connected_components(graph, directed=False)
    cuts = {}
    for edge in shared[result.edge_curve[shared] < 0]:
        cuts.setdefault(_key(*of_face[edge_faces[edge]]), []).append(int(edge))
    if cuts:
        chains = chain_edges(np.array(list(cuts), dtype=int))
    else:
        chains = [(np.array([0]), np.array([], dtype=int), False)]
    order, _, closed = chains[0]
    if len(chains) != 1 or len(order) - int(closed) != count:
        raise InputError("the pattern's faces do not form one row of ruling columns; rebuild it as a strip mesh")
    vertices = {c: np.unique(result.faces[of_face == c]) for c in range(count)}
    ordered = {key: _ordered_cut(result, edges) for key, edges in cuts.items()}
    return _Columns(of_face, order[:-1] if closed else order, closed, vertices, ordered)


def _ordered_cut(result, edges):
    """Ruling edges of one cut, in order from one boundary curve to the other."""
    edges = np.asarray(edges)
    chains = chain_edges(result.edges[edges])
    if len(chains) != 1:
        raise InputError("a cut between two ruling columns is not one line of rulings; rebuild the strip mesh")
    return edges[chains[0][1]]


def _key(a, b):
    return (int(min(a, b)), int(max(a, b)))


def _tabs(result, points, edge_faces, columns, key, width):
    """Glue tabs of one cut, on the side of the column that comes first along the pattern.

    Returns
    -------
    dict of int -> Tab
    """
    owner = _tab_owner(columns, key)
    tabs = {}
    for edge in columns.cuts[key]:
        a, b = result.edges[edge]
        face = next(int(f) for f in edge_faces[edge] if columns.of_face[f] == owner)
        length = np.linalg.norm(points[b] - points[a])
        along = (points[b] - points[a]) / length
        normal = np.array([-along[1], along[0]])
        if np.dot(points[result.faces[face]].mean(axis=0) - points[a], normal) > 0:
            normal = -normal
        inset = min(width, 0.25 * length)
        top = width * normal
        polygon = np.array([points[a], points[a] + inset * along + top, points[b] - inset * along + top, points[b]])
        middle = 0.5 * (points[a] + points[b])
        label_first = middle + (0.5 * width if width > 2 * MIN_LABEL_MM else -MIN_LABEL_MM) * normal
        label_second = middle + max(0.5 * width, MIN_LABEL_MM) * normal
        tabs[int(edge)] = Tab(np.array([a, b]), polygon, label_first, label_second)
    return tabs


def _tab_owner(columns, key):
    """Of the two columns of a cut, the one that owns its tabs (the earlier along the pattern)."""
    position = {int(c): i for i, c in enumerate(columns.order)}
    a, b = key
    last = len(columns.order) - 1
    if columns.closed and {position[a], position[b]} == {0, last}:
        return a if position[a] == last else b
    return a if position[a] < position[b] else b


def _plan(points, columns, tabs, usable, margin_mm, scale):
    """Greedy runs of column positions ``(start, stop)`` that fit the usable sheet area."""
    count = len(columns.order)

    def fits(start, stop, cut):
        return _fit(_span_points(points, columns, tabs, start, stop, cut), usable)[1] <= 1

    if columns.closed and fits(0, count, None):
        return [(0, count)]
    ranges, start = [], 0
    while start < count:
        alone = _fit(_span_points(points, columns, tabs, start, start + 1, columns.right_cut(start + 1)), usable)[1]
        if alone > 1:
            _too_small(start, alone, usable, margin_mm, scale)
        stop = start + 1
        while stop < count and fits(start, stop + 1, columns.right_cut(stop + 1)):
            stop += 1
        ranges.append((start, stop))
        start = stop
    return ranges


def _span_points(points, columns, tabs, start, stop, cut):
    """Pattern points (mm) of the columns at order positions start..stop-1 and of their right cut's tabs."""
    parts = [points[columns.vertices[int(c)]] for c in columns.order[start:stop]]
    if cut is not None:
        parts += [tab.polygon for tab in tabs[cut].values()]
    return np.vstack(parts)


def _fit(points, usable):
    """Best turn of points into the usable rectangle: (angle in radians, size ratio; <= 1 fits)."""
    hull = points[ConvexHull(points).vertices]
    sides = np.roll(hull, -1, axis=0) - hull
    edge_angles = np.mod(-np.arctan2(sides[:, 1], sides[:, 0]), np.pi)
    angles = np.concatenate([[0.0, np.pi / 2], SAMPLED_ANGLES, edge_angles, np.mod(edge_angles + np.pi / 2, np.pi)])
    cos, sin = np.cos(angles)[:, None], np.sin(angles)[:, None]
    x = cos * hull[:, 0] - sin * hull[:, 1]
    y = sin * hull[:, 0] + cos * hull[:, 1]
    ratios = np.maximum(np.ptp(x, axis=1) / usable[0], np.ptp(y, axis=1) / usable[1])
    upright = int(np.argmin(ratios[:2]))
    best = upright if ratios[upright] <= 1 else int(np.argmin(ratios))
    return float(angles[best]), float(ratios[best])


def _too_small(position, ratio, usable, margin_mm, scale):
    need = np.ceil(usable * ratio + 2 * margin_mm)
    raise InputError(
        f"ruling column {position + 1} of the pattern with its glue tabs does not fit the sheet at scale {scale:g}: "
        f"it needs a sheet of at least {need[0]:.0f} x {need[1]:.0f} mm; "
        f"use a larger sheet (--sheet {need[0]:.0f}x{need[1]:.0f}) or a smaller scale"
    )


def _letters(index):
    """Cut names: A, B, ..., Z, AA, AB, ..."""
    text = ""
    index += 1
    while index:
        index, rest = divmod(index - 1, 26)
        text = chr(ord("A") + rest) + text
    return text


def _piece(number, span, cut_keys, names, result, points, sides, columns, tabs):
    """A piece in pattern millimetres (placed later): outline with tabs, scores, rulings, labels."""
    left, right = cut_keys
    faces = np.flatnonzero(np.isin(columns.of_face, columns.order[span[0] : span[1]]))
    used = np.bincount(sides[faces].ravel(), minlength=len(result.edges))
    own = tabs[right] if right is not None else {}
    piece = SheetPiece(
        number=number,
        sheet_size_mm=(0.0, 0.0),
        scale=1.0,
        columns=np.arange(*span),
        faces=faces,
        rotation_deg=0.0,
        offset_mm=np.zeros(2),
        cuts=[names[key] for key in (left, right) if key is not None],
    )
    piece.cut = [_with_tabs(points, loop, own) for loop in boundary_loops(result, used == 1)]
    inside = used == 2
    for run in crease_runs(result, edge_mask=inside):
        lines = {"M": piece.mountain, "V": piece.valley}.get(run.assignment, piece.rulings)
        lines.append(points[run.vertices])
    rulings = np.flatnonzero(inside & (np.asarray(result.edge_kind) == "ruling"))
    piece.rulings += [points[result.edges[edge]] for edge in rulings]
    piece.tab_folds = [tab.polygon[[0, 3]] for tab in own.values()]
    for key, first in ((right, True), (left, False)):
        if key is not None:
            piece.labels += _labels(names[key], columns.cuts[key], tabs[key], points, first)
    return piece


def _place(piece, sheet, usable, scale, tab_width):
    """Turn and move a piece (in pattern mm) onto the middle of its sheet."""
    angle, _ = _fit(np.vstack(piece.cut), usable)
    turned = np.vstack(piece.cut) @ _rotation(angle).T
    piece.sheet_size_mm = (float(sheet[0]), float(sheet[1]))
    piece.scale = float(scale)
    piece.rotation_deg = float(np.degrees(angle))
    piece.offset_mm = 0.5 * sheet - 0.5 * (turned.min(axis=0) + turned.max(axis=0))
    piece.label_height_mm = max(0.5 * tab_width, MIN_LABEL_MM)
    for name in ("cut", "mountain", "valley", "tab_folds", "rulings"):
        setattr(piece, name, [piece.place(p) for p in getattr(piece, name)])
    piece.labels = [
        (text, piece.place(position[None])[0], _readable(angle_deg + piece.rotation_deg))
        for text, position, angle_deg in piece.labels
    ]


def _with_tabs(points, loop, tabs):
    """The loop's points (mm) with each tabbed edge replaced by its tab's three outer sides."""
    by_pair = {_key(*tab.ends): tab for tab in tabs.values()}
    out = [points[loop[0]]]
    for a, b in zip(loop[:-1], loop[1:]):
        tab = by_pair.get(_key(a, b))
        if tab is not None:
            out.extend(tab.polygon[1:3] if tab.ends[0] == a else tab.polygon[2:0:-1])
        out.append(points[b])
    return np.array(out)


def _labels(name, edges, tabs, points, first):
    """Labels of one cut on one side: text, pattern position (mm), angle along the edge (degrees)."""
    labels = []
    for number, edge in enumerate(edges, start=1):
        tab = tabs[int(edge)]
        a, b = points[tab.ends]
        angle = float(np.degrees(np.arctan2(b[1] - a[1], b[0] - a[0])))
        labels.append((f"{name}{number}", tab.label_first if first else tab.label_second, angle))
    return labels


def _readable(angle):
    """A text angle turned by half turns into [-90, 90) degrees, so text never reads upside down."""
    return float((angle + 90.0) % 180.0 - 90.0)


def _rotation(angle):
    cos, sin = np.cos(angle), np.sin(angle)
    return np.array([[cos, -sin], [sin, cos]])


def _flip(points, height):
    """Sheet mm (y up) to SVG user units (y down)."""
    points = np.asarray(points, dtype=float)
    return np.column_stack([points[:, 0], height - points[:, 1]])


def _svg_group(root, name, polylines):
    group = ET.SubElement(root, "g", {"id": name, "fill": "none", **SVG_STYLE[name]})
    for polyline in polylines:
        closed = len(polyline) > 2 and np.allclose(polyline[0], polyline[-1])
        add_poly(group, polyline[:-1] if closed else polyline, closed)


def _svg_labels(root, piece, height):
    group = ET.SubElement(root, "g", {"id": "labels", "font-family": "sans-serif", "text-anchor": "middle"})
    for text, position, angle in piece.labels:
        x, y = _flip(position[None], height)[0]
        attributes = {
            "x": f"{x:.3f}",
            "y": f"{y:.3f}",
            "font-size": f"{piece.label_height_mm:g}",
            "dominant-baseline": "middle",
            "transform": f"rotate({-angle:.3f} {x:.3f} {y:.3f})",
        }
        ET.SubElement(group, "text", attributes).text = text


def _legend(piece, title):
    width, height = piece.sheet_size_mm
    return (
        f"{title}, {width:g} x {height:g} mm, scale {piece.scale:g}. Cut: solid. Mountain scores and glue-tab "
        "folds: dash-dot, on this face. Valley scores: dashed, on the back face. Glue each tab under the same label."
    )


def _dxf_polyline(msp, points, layer):
    closed = len(points) > 2 and np.allclose(points[0], points[-1])
    vertices = points[:-1] if closed else points
    if len(vertices) == 2 and not closed:
        return msp.add_line(*vertices, dxfattribs={"layer": layer})
    return msp.add_lwpolyline(vertices, close=closed, dxfattribs={"layer": layer})
