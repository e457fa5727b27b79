"""``report.html``: one self-contained page with a 3D view, the figures, the harness table and the settings.

Images are inlined as base64 ``data:`` URIs and the interactive 3D viewer
(:mod:`compas_curvefold.io.viewer`) carries its three.js inline; the page
loads no external resources, so it reads the same offline, from a mail
attachment or a USB stick (the tables and figures need no JavaScript).  The
harness table lists every scalar figure of ``result.report``; figures with a
limit in :data:`compas_curvefold.metrics.LIMITS` for the report's ``mode`` get
a pass/fail mark, and the page opens with the verdict.  Nested dictionaries of
the report (settings, inputs, sheets, ...) get a table each, a list of records
a nested table; short lists are written out, longer ones (histories)
summarised by their length and last value.
"""

import base64
import html
import math
import numbers
from pathlib import Path

from compas_curvefold.io.viewer import VIEWER_STYLE
from compas_curvefold.io.viewer import viewer_html
from compas_curvefold.metrics.limits import LIMITS
from compas_curvefold.metrics.limits import PASSES

MIME = {".png": "image/png", ".jpg": "image/jpeg", ".jpeg": "image/jpeg", ".gif": "image/gif", ".svg": "image/svg+xml"}


SHORT_LIST = 4


STYLE = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1100px; color: #222; padding: 0 1em; }
h1 { font-size: 1.6em; } h2 { font-size: 1.2em; margin-top: 2em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.5em 0; }
th, td { border: 1px solid #ccc; padding: 0.3em 0.8em; text-align: left; }
td.number { text-align: right; font-variant-numeric: tabular-nums; }
.pass { color: #11772d; font-weight: bold; } .fail { color: #b00020; font-weight: bold; }
.verdict { font-size: 1.2em; padding: 0.5em 1em; display: inline-block; border: 2px solid; }
img { max-width: 100%; height: auto; border: 1px solid #ddd; }
"""


def write_report_html(path, result, images=("preview.png",)):
    """Write the run's report page.

    Parameters
    ----------
    path : str or os.PathLike
        The ``.html`` file; relative image paths are read from its folder.
    result : FoldResult
    images : sequence of str or os.PathLike
        Pictures to inline, in order; a missing one is named on the page.

    Returns
    -------
    dict
        ``passed`` (bool, or None when the mode has no limits), ``failures``
        (list of figure names), ``images`` (inlined count).
    """
    path = Path(path)
    report = result.report
    limits = LIMITS.get(report.get("mode"), {})
    rows, failures = _harness_rows(report, limits)
    unmeasured = [name for name in limits if report.get(name) is None]
    passed = None if len(unmeasured) == len(limits) else not failures
    figures, inlined = _figures(path.parent, images)
    sections = [
        "<h1>Curved-crease folding report</h1>",
        _verdict(passed, failures, unmeasured),
        _summary(result),
        "<h2>3D view</h2>",
        viewer_html(result),
        "<h2>Figures</h2>",
        figures,
        "<h2>Harness</h2>",
        _table(("figure", "value", "limit", "result"), rows),
    ]
    for name, value in report.items():
        if isinstance(value, dict):
            sections += [f"<h2>{_text(name.capitalize())}</h2>", _table(("name", "value"), _plain_rows(value))]
    if result.history and "history" not in report:
        sections += ["<h2>Convergence history</h2>", _table(("series", "value"), _plain_rows(result.history))]
    page = (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
        f"<title>compas_curvefold report: {_text(report.get('mode', 'result'))}</title>\n"
        f"<style>{STYLE}{VIEWER_STYLE}</style>\n</head>\n<body>\n" + "\n".join(sections) + "\n</body>\n</html>\n"
    )
    path.write_text(page, encoding="utf-8")
    return {"passed": passed, "failures": failures, "images": inlined}


def _harness_rows(report, limits):
    """Table rows of the scalar figures, with limit and mark; and the names that fail."""
    rows, failures = [], []
    for name, value in report.items():
        if isinstance(value, (dict, list, tuple)):
            continue
        mark, limit = "", ""
        if name in limits and value is not None:
            operator, bound = limits[name]
            limit = f"{operator} {bound:g}"
            ok = _passes(operator, value, bound)
            mark = '<span class="pass">&#10004; pass</span>' if ok else '<span class="fail">&#10008; fail</span>'
            if not ok:
                failures.append(name)
        rows.append((_text(name), _cell(value), _text(limit), mark))
    return rows, failures


def _passes(operator, value, bound):
    if isinstance(value, numbers.Real) and math.isnan(value):
        return False
    return PASSES[operator](value, bound)


def _plain_rows(mapping):
    """Rows of a name/value table: records (a list of dicts) as a nested table, other lists summarised."""
    rows = []
    for name, value in mapping.items():
        if isinstance(value, (list, tuple)) and value and all(isinstance(item, dict) for item in value):
            header = list(dict.fromkeys(key for item in value for key in item))
            records = [tuple(_cell(item.get(key)) for key in header) for item in value]
            rows.append((_text(name), _table(header, records)))
        elif isinstance(value, (list, tuple)) and len(value) > SHORT_LIST:
            rows.append((_text(name), f"{len(value)} values, last {_text(_format(value[-1]))}"))
        else:
            rows.append((_text(name), _cell(value)))
    return rows


def _figures(folder, images):
    parts, inlined = [], 0
    for image in images:
        file = Path(image) if Path(image).is_absolute() else folder / image
        if not file.is_file():
            parts.append(f"<p>Image <code>{_text(str(image))}</code> was not found when this page was written.</p>")
            continue
        mime = MIME.get(file.suffix.lower(), "application/octet-stream")
        data = base64.b64encode(file.read_bytes()).decode("ascii")
        parts.append(f'<p><img src="data:{mime};base64,{data}" alt="{_text(file.name)}"></p>')
        inlined += 1
    return "\n".join(parts), inlined


def _verdict(passed, failures, unmeasured):
    if passed is None:
        return "<p>No harness limits apply to the figures of this report; they are shown without a verdict.</p>"
    if passed:
        lines = ['<p class="verdict pass">&#10004; Every judged figure meets its limit.</p>']
    else:
        lines = [f'<p class="verdict fail">&#10008; Limits not met: {_text(", ".join(failures))}.</p>']
    if unmeasured:
        lines.append(f"<p>Not in this report, so not judged: {_text(', '.join(unmeasured))}.</p>")
    return "\n".join(lines)


def curve_count(count):
    """How a model's curves are used: ``6 curves: 2 sheet edges, 4 folds`` (the first and last bound the sheet)."""
    folds = max(count - 2, 0)
    return f"{count} curves: {min(count, 2)} sheet edges, {folds} fold{'' if folds == 1 else 's'}"


def _summary(result):
    units = _text(result.units)
    kind = "closed rings" if result.closed else "open strips"
    size = f"{len(result.folded)} vertices, {len(result.faces)} faces"
    return f"<p>{curve_count(len(result.design_curves))} ({kind}), {size}; units {units}.</p>"


def _table(header, rows):
    head = "".join(f"<th>{_text(name)}</th>" for name in header)
    body = "\n".join("<tr>" + "".join(_td(cell) for cell in row) + "</tr>" for row in rows)
    return f"<table>\n<tr>{head}</tr>\n{body}\n</table>"


def _td(cell):
    if isinstance(cell, tuple):
        return f'<td class="number">{cell[0]}</td>'
    return f"<td>{cell}</td>"


def _cell(value):
    """A value as table cell content; numbers as ``(text,)`` so they are right-aligned."""
    text = _text(_format(value))
    return (text,) if isinstance(value, numbers.Real) and not isinstance(value, bool) else text


def _format(value):
    if isinstance(value, (list, tuple)):
        return ", ".join(_format(item) for item in value)
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        return f"{float(value):.4g}"
    if value is None:
        return "-"
    return str(value)


def _text(value):
    return html.escape(str(value), quote=True)
