r"""The flat pattern as SVG at true physical size: one drawing for people and plotters, one for Origami Simulator.

``pattern.svg`` (:func:`write_svg`) is for people and plotters: opaque lines in
the origami diagram convention (``LINE_STYLES``: mountain red dash-dot, valley
blue dashed, boundary solid black, rulings thin light grey, creases that stay
flat grey dotted), every crease curve labelled ``crease <i>`` as in
``report.json`` and ``result.3dm``, and below the pattern a legend and a scale
bar.  Its user unit is the millimetre.

``pattern.origami-simulator.svg`` (:func:`write_origami_simulator_svg`) follows
Origami Simulator's import convention.  Colours: boundary ``#000000``, mountain
``#ff0000``, valley ``#0000ff``, facets ``#ffff00`` (the rulings, whatever their
small fold angle's sign, and crease edges assigned ``F``).  Every fold line
carries ``opacity`` = \|fold angle\| / 180 and ``stroke-opacity="1"``, which
Origami Simulator multiplies into the target angle.

Structure of the Origami Simulator file, chosen so that the import is exact and
the file is readable:

* Origami Simulator reads one opacity per element, and a curved crease's fold
  angle changes along it, so every crease edge is its own ``<line>``.
* The lines of one crease curve sit in one group ``<g id="crease-<curve>"
  class="crease" data-curve="<curve>">``, with one child group ``<g
  class="crease-run" data-assignment="M|V|F">`` per run of one assignment, so
  each crease appears exactly once, in order along the curve.  Groups carry no
  transform (Origami Simulator composes ancestors' transforms, so none is safest).
* Each boundary loop (the outer one, and the hole of a ring pattern) is one
  closed ``<polygon>`` through every boundary vertex, in ``<g id="boundary">``.
* Rulings are ``<line>`` elements in ``<g id="rulings">``.

Every line has ``data-edge``, the edge index in the result.  ``width`` and
``height`` are in mm, so the page prints at true size; the ``viewBox`` spans
the same page in hundredths of a millimetre (``USER_UNITS_PER_MM``), because
Origami Simulator merges vertices closer than 3 user units on import: at 0.01
mm per unit, vertices 0.03 mm apart stay apart, so fine meshes of small-scale
models survive.  Both drawings show the pattern seen from +z (SVG y points
down, so model y is flipped), with a margin of ``MARGIN_MM`` around it.
"""

import xml.etree.ElementTree as ET

import numpy as np

from compas_curvefold.io.drawing import boundary_loops
from compas_curvefold.io.drawing import crease_runs
from compas_curvefold.io.drawing import flat_extent
from compas_curvefold.io.drawing import mm_per_unit
from compas_curvefold.io.drawing import ruling_edges
from compas_curvefold.io.drawing import scale_text

SVG_NS = "http://www.w3.org/2000/svg"


MARGIN_MM = 5.0


USER_UNITS_PER_MM = 100.0


COLOURS = {"B": "#000000", "M": "#ff0000", "V": "#0000ff", "F": "#ffff00", "ruling": "#ffff00"}
"""Origami Simulator's import colours by assignment (``ruling``: the facet lines)."""


LINE_STYLES = {
    "B": {"stroke": "#000000", "width": 1.0, "dashes": (), "label": "cut: sheet boundary (solid)"},
    "M": {"stroke": "#d40000", "width": 1.0, "dashes": (6, 2, 1, 2), "label": "mountain fold (red dash-dot)"},
    "V": {"stroke": "#0044d4", "width": 1.0, "dashes": (6, 3), "label": "valley fold (blue dashed)"},
    "F": {"stroke": "#808080", "width": 0.8, "dashes": (1, 2), "label": "crease left flat (grey dotted)"},
    "ruling": {"stroke": "#c8c8c8", "width": 0.5, "dashes": (), "label": "ruling: straight, do not score"},
}
"""Line styles of the drawings for people and plotters: colour, width and dash
lengths as multiples of the base stroke width, legend text."""


def stroke_attributes(kind, width):
    """SVG stroke attributes of a line of ``LINE_STYLES[kind]`` with base stroke ``width`` (user units).

    Returns
    -------
    dict of str -> str
        ``stroke``, ``stroke-width`` and, for dashed styles, ``stroke-dasharray``.
    """
    style = LINE_STYLES[kind]
    attributes = {"stroke": style["stroke"], "stroke-width": _number(style["width"] * width)}
    if style["dashes"]:
        attributes["stroke-dasharray"] = " ".join(_number(d * width) for d in style["dashes"])
    return attributes


def write_svg(path, result, scale=1.0, units_to_mm=None):
    """Write the flat pattern for people and plotters at true size: opaque line styles, labels, legend, scale bar.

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
        ``width_mm``, ``height_mm`` (the page), ``pattern_mm`` (the pattern's
        bounding box), ``creases`` (crease curves drawn), ``runs``, ``labels``
        (text of the crease labels) and ``scale_bar_mm`` (the bar's length).
    """
    k = mm_per_unit(result, scale, units_to_mm)
    points = result.flat * k
    low, size = flat_extent(points)
    stroke = max(0.3, 0.001 * float(size.max()))
    font = max(2.5, 0.015 * float(size.max()))
    runs = crease_runs(result)
    kinds = ["B", "M", "V"] + (["F"] if any(run.assignment == "F" for run in runs) else []) + ["ruling"]
    bar = _scale_bar_length(size[0])
    notes = [f"scale {scale_text(scale)}: 1 model unit ({result.units}) = {k:g} mm; seen from the front face"]
    legend_width = max(9 * font + 0.6 * font * len(LINE_STYLES[kind]["label"]) for kind in kinds)
    legend_width = max(legend_width, 0.6 * font * len(notes[0]), bar + 8 * font)
    row = 1.7 * font
    legend_height = row * (len(kinds) + 2)
    page = np.array([max(size[0], legend_width), size[1] + MARGIN_MM + legend_height]) + 2 * MARGIN_MM
    xy = np.column_stack([points[:, 0] - low[0] + MARGIN_MM, low[1] + size[1] - points[:, 1] + MARGIN_MM])
    root = svg_document(page[0], page[1], f"Crease pattern, scale {scale_text(scale)}")
    drawing = ET.SubElement(root, "g", {"id": "pattern", "fill": "none", "stroke-linejoin": "round"})
    rulings = ET.SubElement(drawing, "g", {"id": "rulings", **stroke_attributes("ruling", stroke)})
    for edge in ruling_edges(result):
        add_line(rulings, *xy[result.edges[edge]], data_edge=edge)
    creases = ET.SubElement(drawing, "g", {"id": "creases"})
    groups = {}
    for run in runs:
        if run.curve not in groups:
            groups[run.curve] = ET.SubElement(
                creases, "g", {"id": f"crease-{run.curve}", "class": "crease", "data-curve": str(run.curve)}
            )
        add_poly(
            groups[run.curve],
            xy[run.vertices[:-1] if run.closed else run.vertices],
            run.closed,
            **{"class": "crease-run", "data-assignment": run.assignment},
            **stroke_attributes(run.assignment, stroke),
        )
    boundary = ET.SubElement(drawing, "g", {"id": "boundary", **stroke_attributes("B", stroke)})
    for loop in boundary_loops(result):
        add_poly(boundary, xy[loop[:-1]], True)
    labels = _add_crease_labels(root, runs, xy, font)
    top = MARGIN_MM + size[1] + MARGIN_MM
    _add_legend(root, kinds, notes, (MARGIN_MM, top), font, row, stroke)
    _add_scale_bar(root, bar, (MARGIN_MM, top + row * (len(kinds) + 1)), font, stroke)
    save_svg(root, path)
    return {
        "width_mm": float(page[0]),
        "height_mm": float(page[1]),
        "pattern_mm": [float(size[0]), float(size[1])],
        "creases": len(groups),
        "runs": len(runs),
        "labels": labels,
        "scale_bar_mm": bar,
    }


def write_origami_simulator_svg(path, result, scale=1.0, units_to_mm=None):
    """Write the flat pattern in Origami Simulator's import convention at true size.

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


def _add_text(parent, text, position, font, angle=0.0, anchor="start"):
    """Append a ``<text>`` at ``position`` (user units), turned ``angle`` degrees clockwise."""
    x, y = (_number(v) for v in position)
    attributes = {"x": x, "y": y, "font-size": _number(font), "text-anchor": anchor}
    if angle:
        attributes["transform"] = f"rotate({_number(angle)} {x} {y})"
    element = ET.SubElement(parent, "text", attributes)
    element.text = text
    return element


def _add_crease_labels(root, runs, xy, font):
    """Label every crease curve ``crease <i>`` beside the middle of its longest run, along the crease."""
    group = ET.SubElement(root, "g", {"id": "labels", "font-family": "sans-serif", "fill": "#000000"})
    labels = []
    for curve in sorted({run.curve for run in runs}):
        run = max((r for r in runs if r.curve == curve), key=lambda r: len(r.vertices))
        middle = len(run.vertices) // 2
        a, b = xy[run.vertices[max(middle - 1, 0)]], xy[run.vertices[min(middle + 1, len(run.vertices) - 1)]]
        direction = (b - a) / max(np.linalg.norm(b - a), 1e-12)
        if direction[0] < 0:
            direction = -direction
        normal = np.array([direction[1], -direction[0]])
        angle = float(np.degrees(np.arctan2(direction[1], direction[0])))
        position = xy[run.vertices[middle]] + 0.6 * font * normal
        text = f"crease {curve}"
        _add_text(group, text, position, font, angle, anchor="middle")
        labels.append(text)
    return labels


def _add_legend(root, kinds, notes, corner, font, row, stroke):
    """One row per line style (a sample and its meaning), then the notes, from ``corner`` downwards."""
    group = ET.SubElement(root, "g", {"id": "legend", "font-family": "sans-serif", "fill": "none"})
    x, y = corner
    for number, kind in enumerate(kinds):
        middle = y + (number + 0.5) * row
        add_poly(group, [(x, middle), (x + 8 * font, middle)], False, **stroke_attributes(kind, stroke))
        _add_text(group, LINE_STYLES[kind]["label"], (x + 9 * font, middle + 0.35 * font), font).set("fill", "#000000")
    for number, note in enumerate(notes):
        _add_text(group, note, (x, y + (len(kinds) + number + 0.5) * row + 0.35 * font), font).set("fill", "#000000")


def _add_scale_bar(root, length, corner, font, stroke):
    """A bar ``length`` mm long with end ticks and its length written beside it."""
    group = ET.SubElement(root, "g", {"id": "scale-bar", "stroke": "#000000", "stroke-width": _number(stroke)})
    x, y = corner[0], corner[1] + 0.5 * font
    add_line(group, (x, y), (x + length, y))
    for end in (x, x + length):
        add_line(group, (end, y - 0.4 * font), (end, y + 0.4 * font))
    _add_text(group, f"{length:g} mm", (x + length + font, y + 0.35 * font), font).attrib.update(
        {"stroke": "none", "fill": "#000000", "font-family": "sans-serif"}
    )


def _scale_bar_length(width_mm):
    """The longest of 1, 2, 5 x 10^n mm that is at most a third of ``width_mm`` (at least 1 mm)."""
    lengths = [m * 10.0**n for n in range(0, 6) for m in (1, 2, 5)]
    fitting = [length for length in lengths if length <= width_mm / 3]
    return fitting[-1] if fitting else 1.0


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
