"""The output folder: writers registered by file name, written all at once (DESIGN.md §4 "Output folder")."""

import os
import shutil
import tempfile
import time

from compas_curvefold.errors import InputError
from compas_curvefold.io.report_json import write_report_json


def check_output_dir(out_dir):
    """Raise InputError when ``out_dir`` cannot be an output folder."""
    if os.path.exists(out_dir) and not os.path.isdir(out_dir):
        raise InputError(f"output path {out_dir} is a file; give a folder for --out")
    parent = os.path.dirname(os.path.abspath(out_dir))
    if not os.path.isdir(parent):
        raise InputError(f"the folder {parent} does not exist; create it or choose another --out")


def write_outputs(result, out_dir, writers=None, progress=None):
    """Write the output folder (DESIGN.md §4) all at once.

    Files are written into a temporary folder beside ``out_dir`` and moved in
    when every writer has succeeded, so a failed run leaves nothing half
    written.

    Parameters
    ----------
    result : FoldResult
    out_dir : str
    writers : dict of str -> callable, optional
        File (or folder) name -> ``writer(path, result)``; by default every output.
    progress : callable, optional
        ``progress(name, seconds)`` after each writer has finished (seconds of wall time).

    Returns
    -------
    list of str
        The paths written.
    """
    check_output_dir(out_dir)
    writers = writers or default_writers()
    parent = os.path.dirname(os.path.abspath(out_dir))
    staging = tempfile.mkdtemp(prefix=".curvefold-", dir=parent)
    try:
        for name, writer in writers.items():
            clock = time.perf_counter()
            writer(os.path.join(staging, name), result)
            if progress is not None:
                progress(name, time.perf_counter() - clock)
        os.makedirs(out_dir, exist_ok=True)
        written = []
        for name in writers:
            target = os.path.join(out_dir, name)
            if os.path.isdir(target):
                shutil.rmtree(target)
            os.replace(os.path.join(staging, name), target)
            written.append(target)
        return written
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def _write_result_3dm(path, result):
    from compas_curvefold.io.rhino.write import write_result_3dm

    surface = result.surface.to_nurbs() if result.surface is not None else None
    write_result_3dm(path, result, surface_data=surface)


def _write_svg(path, result):
    from compas_curvefold.io.svg import write_svg

    write_svg(path, result, scale=result.report.get("scale", 1.0))


def _write_origami_simulator_svg(path, result):
    from compas_curvefold.io.svg import write_origami_simulator_svg

    write_origami_simulator_svg(path, result, scale=result.report.get("scale", 1.0))


def _write_dxf(path, result):
    from compas_curvefold.io.dxf import write_dxf

    write_dxf(path, result, scale=result.report.get("scale", 1.0))


def _write_preview(path, result):
    from compas_curvefold.io.preview import write_preview_png

    write_preview_png(path, result)


def _write_html(path, result):
    from compas_curvefold.io.html import write_report_html

    write_report_html(path, result, images=("preview.png",))


def default_writers():
    """File name -> writer for every output of the folder, in writing order (the page inlines the preview)."""
    from compas_curvefold.io.fold import write_fold
    from compas_curvefold.io.obj import write_obj

    return {
        "pattern.fold": write_fold,
        "report.json": write_report_json,
        "result.3dm": _write_result_3dm,
        "pattern.svg": _write_svg,
        "pattern.origami-simulator.svg": _write_origami_simulator_svg,
        "pattern.dxf": _write_dxf,
        "folded.obj": write_obj,
        "preview.png": _write_preview,
        "report.html": _write_html,
    }


def sheet_writers(result, sheet_size_mm, scale=1.0):
    """Writers for the pattern split onto sheets, and the split's summary in ``result.report["sheets"]``.

    The split is planned here, before anything is written, so a pattern that
    cannot be split onto such sheets fails as bad input with nothing written.

    Returns
    -------
    dict of str -> callable
        ``"sheets"``: a folder with one SVG per sheet and ``sheets.dxf`` (a layer set per sheet).
    """
    from compas_curvefold.io.sheets import sheets_summary
    from compas_curvefold.io.sheets import split_into_sheets
    from compas_curvefold.io.sheets import write_sheets_dxf
    from compas_curvefold.io.sheets import write_sheets_svg

    pieces = split_into_sheets(result, sheet_size_mm=sheet_size_mm, scale=scale)
    result.report["sheets"] = sheets_summary(pieces)

    def write(path, _result):
        os.makedirs(path)
        write_sheets_svg(path, pieces)
        write_sheets_dxf(os.path.join(path, "sheets.dxf"), pieces)

    return {"sheets": write}
