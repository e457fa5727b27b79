"""The flat pattern as an SVG in Origami Simulator's conventions, at true physical size.

Colours: boundary ``#000000``, mountain ``#ff0000``, valley ``#0000ff``,
rulings and flat creases (``F``, folded less than 0.5 degrees) ``#ffff00``
(Origami Simulator's facet lines, whatever their small fold angle's sign).
Every fold line carries ``opacity`` = \\|fold angle\\| / 180 and
``stroke-opacity="1"``, which Origami Simulator multiplies into the target angle.

Structure, chosen so that the import is exact and the file is readable:

* Origami Simulator reads one opacity per element, and a curved crease's fold
  angle changes along it, so every crease edge is its own ``<line>``.
* The lines of one crease curve sit in one group ``<g id="crease-<curve>"
  class="crease" data-curve="<curve>">``, with one child group ``<g
  class="crease-run" data-assignment="M|V|F">`` per mountain/valley run, so each
  crease appears exactly once, in order along the curve.  Groups carry no
  transform (Origami Simulator composes ancestors' transforms, so none is safest).
* Each boundary loop (the outer one, and the hole of a ring pattern) is one
  closed ``<polygon>`` through every boundary vertex, in ``<g id="boundary">``.
* Rulings are ``<line>`` elements in ``<g id="rulings">``.

Every line has ``data-edge``, the edge index in the result.  ``width`` and
``height`` are in mm, so the page prints at true size; the ``viewBox`` spans
the same page in hundredths of a millimetre (``USER_UNITS_PER_MM``), because
Origami Simulator merges vertices closer than 3 user units on import: at 0.01
mm per unit, vertices 0.03 mm apart stay apart, so fine meshes of small-scale
models survive.  The pattern is seen from +z (SVG y points down, so model y is
flipped), with a margin of ``MARGIN_MM`` around it.
"""

import xml.etree.ElementTree as ET

import numpy as np

from compas_curvefold.io.drawing import boundary_loops
from compas_curvefold.io.drawing import crease_runs
from compas_curvefold.io.drawing import flat_extent
from compas_curvefold.io.drawing import mm_per_unit
from compas_curvefold.io.drawing import ruling_edges

SVG_NS = "http://www.w3.org/2000/svg"


MARGIN_MM = 5.0


USER_UNITS_PER_MM = 100.0


COLOURS = {"B": "#000000", "M": "#ff0000", "V": "#0000ff", "F": "#ffff00", "ruling": "#ffff00"}


def write_svg(path, result, scale=1.0, units_to_mm=None):
    """Write the flat pattern as an Origami Simulator SVG at true size.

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
    dict
        ``width_mm``, ``height_mm`` (the page) and ``pattern_mm`` (the pattern's
        bounding box), ``creases`` (crease curves drawn), ``runs``.
    """
    k = mm_per_unit(result, scale, units_to_mm)
    points = result.flat * k
    low, size = flat_extent(points)
    page = size + 2 * MARGIN_MM
    mm = np.column_stack([points[:, 0] - low[0] + MARGIN_MM, low[1] + size[1] - points[:, 1] + MARGIN_MM])
    xy = mm * USER_UNITS_PER_MM
    stroke = max(0.25, 0.0015 * float(page.max())) * USER_UNITS_PER_MM
    title = f"Crease pattern, 1 model unit = {k:g} mm"
    root = svg_document(page[0], page[1], title, USER_UNITS_PER_MM)
    _add_rulings(root, result, xy, 0.6 * stroke)
    runs = crease_runs(result)
    _add_creases(root, result, xy, runs, stroke)
    _add_boundary(root, result, xy, stroke)
    save_svg(root, path)
    return {
        "width_mm": float(page[0]),
        "height_mm": float(page[1]),
        "pattern_mm": [float(size[0]), float(size[1])],
        "creases": len({run.curve for run in runs}),
        "runs": len(runs),
    }


def svg_document(width_mm, height_mm, title, units_per_mm=1.0):
    """An ``<svg>`` root of the given size in mm, ``units_per_mm`` user units per mm, with a ``<title>``."""
    box = f"0 0 {_number(width_mm * units_per_mm)} {_number(height_mm * units_per_mm)}"
    root = ET.Element(
        "svg",
        {
            "xmlns": SVG_NS,
            "version": "1.1",
            "width": f"{_number(width_mm)}mm",
            "height": f"{_number(height_mm)}mm",
            "viewBox": box,
        },
    )
    ET.SubElement(root, "title").text = title
    return root


def save_svg(root, path):
    """Write an element tree as an SVG file with an XML declaration."""
    ET.indent(root)
    ET.ElementTree(root).write(str(path), encoding="utf-8", xml_declaration=True)


def add_line(parent, a, b, **attributes):
    """Append a ``<line>`` from ``a`` to ``b`` (2D, user units); keyword names use ``_`` for ``-``."""
    values = {"x1": a[0], "y1": a[1], "x2": b[0], "y2": b[1]}
    element = ET.SubElement(parent, "line", {name: _number(v) for name, v in values.items()})
    _set(element, attributes)
    return element


def add_poly(parent, points, closed, **attributes):
    """Append a ``<polygon>`` (closed) or ``<polyline>`` through ``points`` (k, 2)."""
    text = " ".join(f"{_number(x)},{_number(y)}" for x, y in points)
    element = ET.SubElement(parent, "polygon" if closed else "polyline", {"points": text, "fill": "none"})
    _set(element, attributes)
    return element


def _add_rulings(root, result, xy, stroke):
    group = ET.SubElement(root, "g", {"id": "rulings"})
    for edge in ruling_edges(result):
        a, b = result.edges[edge]
        add_line(group, xy[a], xy[b], data_edge=edge, **_fold_style(COLOURS["ruling"], result.fold_angle[edge], stroke))


def _add_creases(root, result, xy, runs, stroke):
    creases = ET.SubElement(root, "g", {"id": "creases"})
    groups = {}
    for run in runs:
        if run.curve not in groups:
            groups[run.curve] = ET.SubElement(
                creases, "g", {"id": f"crease-{run.curve}", "class": "crease", "data-curve": str(run.curve)}
            )
        group = ET.SubElement(groups[run.curve], "g", {"class": "crease-run", "data-assignment": run.assignment})
        for a, b, edge in zip(run.vertices[:-1], run.vertices[1:], run.edges):
            style = _fold_style(COLOURS[run.assignment], result.fold_angle[edge], stroke)
            add_line(group, xy[a], xy[b], data_edge=edge, **style)


def _add_boundary(root, result, xy, stroke):
    group = ET.SubElement(root, "g", {"id": "boundary"})
    for number, loop in enumerate(boundary_loops(result)):
        add_poly(
            group,
            xy[loop[:-1]],
            True,
            id=f"boundary-{number}",
            data_loop="outer" if number == 0 else "hole",
            stroke=COLOURS["B"],
            stroke_width=stroke,
            stroke_linejoin="round",
        )


def _fold_style(colour, angle, stroke):
    """Stroke attributes of a fold line: Origami Simulator reads the angle from the opacity."""
    return {
        "stroke": colour,
        "stroke_width": stroke,
        "opacity": f"{min(abs(float(angle)) / 180.0, 1.0):.6f}",
        "stroke_opacity": "1",
        "stroke_linecap": "round",
    }


def _set(element, attributes):
    for name, value in attributes.items():
        text = value if isinstance(value, str) else _number(value)
        element.set(name.replace("_", "-"), text)


def _number(value):
    """A coordinate or length as short text: 4 decimals (0.1 micrometre), no trailing zeros."""
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    text = f"{float(value):.4f}".rstrip("0").rstrip(".")
    return "0" if text == "-0" else text
