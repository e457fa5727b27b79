"""The flat pattern as a fabrication DXF in millimetres (laser cutter, plotter, knife cutter).

Layers (the layer name tells the machine operator what to do; colours are
for the screen only, never red/blue, which many laser shops read as cut):

======================  ==========  ============================================
layer                   linetype    contents
======================  ==========  ============================================
``CUT``                 Continuous  boundary: closed outer loop (+ hole loop)
``SCORE_MOUNTAIN``      DASHDOT     mountain creases, one polyline per run
``SCORE_VALLEY``        DASHED      valley creases, one polyline per run
``RULINGS``             Continuous  straight rulings; off and not plotted
``NOTES``               Continuous  legend; not plotted
======================  ==========  ============================================

Linetypes follow the origami diagram convention (valley dashed, mountain
dash-dot).  Mountain and valley are seen from the drawing's face (the flat pattern seen
from +z).  A fold is scored on its outside, so ``SCORE_MOUNTAIN`` is scored on
this face and ``SCORE_VALLEY`` on the back (flip the sheet left to right and
mirror that layer).  ``$INSUNITS`` = 4 (millimetres); coordinates are model
units x ``units_to_mm`` x ``scale``.
"""

import ezdxf

from compas_curvefold.io.drawing import boundary_loops
from compas_curvefold.io.drawing import crease_runs
from compas_curvefold.io.drawing import flat_extent
from compas_curvefold.io.drawing import mm_per_unit
from compas_curvefold.io.drawing import ruling_edges

LINETYPE_SCALE = 4.0


LAYERS = {
    "CUT": {"color": 7, "linetype": "Continuous"},
    "SCORE_MOUNTAIN": {"color": 6, "linetype": "DASHDOT"},
    "SCORE_VALLEY": {"color": 4, "linetype": "DASHED"},
    "RULINGS": {"color": 8, "linetype": "Continuous"},
    "NOTES": {"color": 8, "linetype": "Continuous"},
}


NOT_CUT = ("RULINGS", "NOTES", "FRAME")


OFF = ("RULINGS",)


SCORE_LAYER = {"M": "SCORE_MOUNTAIN", "V": "SCORE_VALLEY", "F": "RULINGS"}
"""Layer of a crease run by assignment: a flat crease (F, folded < 0.5 degrees) is neither cut nor scored."""


LEGEND = (
    "CUT: cut through (outer boundary{holes}).",
    "SCORE_MOUNTAIN (dash-dot): mountain folds as seen on this face; score on this face.",
    "SCORE_VALLEY (dashed): valley folds as seen on this face; score on the back face "
    "(flip the sheet left to right and mirror this layer).",
    "RULINGS: straight ruling lines, for reference only; layer off, do not cut or score.",
    "Units: millimetres. Scale {scale}. 1 model unit ({units}) = {mm:g} mm on the sheet.",
)


def write_dxf(path, result, scale=1.0, units_to_mm=None):
    """Write the flat pattern as a DXF with CUT / SCORE_* / RULINGS layers, in mm.

    Parameters
    ----------
    path : str or os.PathLike
    result : FoldResult
    scale : float
        Model scale (``1 / 20`` for a 1:20 model).
    units_to_mm : float, optional
        Millimetres per model unit; by default from ``result.units``.

    Returns
    -------
    dict of str -> int
        Entities written per layer.
    """
    k = mm_per_unit(result, scale, units_to_mm)
    points = result.flat * k
    doc = new_document(LAYERS)
    msp = doc.modelspace()
    counts = dict.fromkeys(LAYERS, 0)
    loops = boundary_loops(result)
    for loop in loops:
        msp.add_lwpolyline(points[loop[:-1]], close=True, dxfattribs={"layer": "CUT"})
        counts["CUT"] += 1
    for run in crease_runs(result):
        layer = SCORE_LAYER[run.assignment]
        vertices = run.vertices[:-1] if run.closed else run.vertices
        msp.add_lwpolyline(points[vertices], close=run.closed, dxfattribs={"layer": layer})
        counts[layer] += 1
    for edge in ruling_edges(result):
        msp.add_line(*points[result.edges[edge]], dxfattribs={"layer": "RULINGS"})
        counts["RULINGS"] += 1
    holes = ", hole" if len(loops) > 1 else ""
    notes = [line.format(holes=holes, scale=_ratio(scale), units=result.units, mm=k) for line in LEGEND]
    low, size = flat_extent(points)
    add_notes(msp, notes, low, max(size[0], 150.0), "NOTES")
    counts["NOTES"] += 1
    doc.saveas(str(path))
    return counts


def new_document(layers):
    """A DXF R2010 document in millimetres with the standard linetypes and the given layers.

    Parameters
    ----------
    layers : dict of str -> dict
        Layer name -> ``color`` (ACI) and ``linetype``; names in ``NOT_CUT`` are
        not plotted, names in ``OFF`` are switched off (matched by suffix, so
        ``SHEET_2_RULINGS`` behaves as ``RULINGS``).
    """
    doc = ezdxf.new("R2010", setup=True, units=ezdxf.units.MM)
    doc.header["$MEASUREMENT"] = 1
    doc.header["$LTSCALE"] = LINETYPE_SCALE
    for name, style in layers.items():
        layer = doc.layers.add(name, color=style["color"], linetype=style["linetype"])
        if name.endswith(NOT_CUT):
            layer.dxf.plot = 0
        if name.endswith(OFF):
            layer.off()
    return doc


def add_notes(msp, lines, corner, width, layer, height=3.5):
    """Write legend lines as one MTEXT just below ``corner`` (its top-left), ``width`` and text height in mm."""
    attributes = {"layer": layer, "char_height": height, "width": width}
    text = msp.add_mtext("\\P".join(lines), dxfattribs=attributes)
    text.set_location((corner[0], corner[1] - 2 * height), attachment_point=1)
    return text


def _ratio(scale):
    """``1:20`` for 0.05, ``1:1`` for 1, ``2:1`` for 2."""
    if scale >= 1:
        return f"{scale:g}:1"
    return f"1:{1 / scale:g}"
