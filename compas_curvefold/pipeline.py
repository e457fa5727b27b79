"""The whole job: a target surface and crease curves in, a FoldResult out.

:func:`model_from_3dm` and :func:`model_from_pattern` make a :class:`Model`;
:func:`fold` runs the stages of DESIGN.md §1 on it (order and orient the
creases, build the strip mesh, develop it, unfold it, measure it);
:func:`write_outputs` writes the output folder.
"""

import os
import shutil
import tempfile
import time
from dataclasses import dataclass
from dataclasses import field
from typing import Any
from typing import List
from typing import Optional

import numpy as np

from compas_curvefold import __version__
from compas_curvefold.curves import CreaseCurve
from compas_curvefold.curves import prepare_creases
from compas_curvefold.develop import DevelopSettings
from compas_curvefold.develop import develop
from compas_curvefold.errors import InputError
from compas_curvefold.exact import ExactSettings
from compas_curvefold.exact import develop_exact
from compas_curvefold.mesh import strip_mesh
from compas_curvefold.metrics import assign_mountain_valley
from compas_curvefold.metrics import fold_angles
from compas_curvefold.metrics import measure
from compas_curvefold.pattern import flow_along_surface
from compas_curvefold.result import FoldResult
from compas_curvefold.unfold import UnfoldSettings
from compas_curvefold.unfold import unfold

MODES = ("kangaroo", "exact")
"""Solve modes :func:`fold` offers."""


@dataclass
class Model:
    """What a run starts from.

    Attributes
    ----------
    curves : list of CreaseCurve
        Design crease curves in any order and orientation, model units.
    surface : target surface, optional
        The surface the creases were drawn on (``compas_curvefold.surfaces``).
    units : str
        rhino3dm unit system name.
    name : str
    found : list of str
        What the reader found (for the report and the console).
    """

    curves: List[CreaseCurve]
    surface: Optional[Any] = None
    units: str = "Meters"
    name: str = "model"
    found: List[str] = field(default_factory=list)


def model_from_pattern(surface, pattern, name="pattern"):
    """A model from a 2D crease pattern flowed onto a target surface (FlowAlongSrf)."""
    return Model(flow_along_surface(pattern, surface), surface, "Meters", name)


def model_from_3dm(path, surface_layer="surface", crease_layer="creases"):
    """A model from a .3dm file: the target surface and crease curves (DESIGN.md §4 "Input .3dm")."""
    from compas_curvefold.io.rhino import read_model
    from compas_curvefold.nurbs import NurbsCurve
    from compas_curvefold.surfaces import NurbsTargetSurface

    data = read_model(path, surface_layer=surface_layer, crease_layer=crease_layer)
    curves = []
    for name, curve in zip(data.curve_names, data.curves):
        evaluator = NurbsCurve(curve)
        curves.append(CreaseCurve(evaluator.polyline(), closed=evaluator.is_closed, name=name))
    stem = os.path.splitext(os.path.basename(path))[0]
    return Model(curves, NurbsTargetSurface(data.surface), data.units, stem, list(data.found))


def fold_result(mesh, flat, design_curves=(), units="Meters"):
    """A FoldResult from a folded strip mesh and its flat pattern (n, 2).

    Fold angles (FOLD convention) and mountain/valley assignments are
    measured on the folded mesh.

    Parameters
    ----------
    mesh : StripMesh
        The folded mesh.
    flat : (n, 2) float
    design_curves : sequence of CreaseCurve or (k, 3) float
    units : str
    """
    angles = fold_angles(mesh.vertices, mesh.faces, mesh.edges, mesh.edge_faces)
    return FoldResult(
        folded=mesh.vertices,
        flat=np.asarray(flat, dtype=float)[:, :2].copy(),
        faces=mesh.faces,
        edges=mesh.edges,
        edge_kind=mesh.edge_kind,
        fold_angle=angles,
        assignment=assign_mountain_valley(angles, mesh.edge_kind),
        edge_curve=mesh.edge_curve,
        design_curves=[np.asarray(getattr(c, "points", c), dtype=float) for c in design_curves],
        closed=mesh.closed,
        units=units,
    )


def _prefixed(prefix, history):
    return {f"{prefix}:{key}": [float(v) for v in values] for key, values in history.items()}


def _kangaroo_stages(untouched, curves, develop_settings, unfold_settings, tell):
    """Kangaroo mode: develop, then unfold; the folded mesh, flat pattern, report figures, settings and history."""
    developed = develop(untouched, curves, develop_settings, progress=lambda i, t: tell("develop", i, t))
    flattened = unfold(developed.mesh, unfold_settings, progress=lambda i, t: tell("unfold", i, t))
    figures = dict(
        iterations=developed.iterations + flattened.iterations,
        develop_iterations=developed.iterations,
        unfold_iterations=flattened.iterations,
        converged=bool(flattened.converged),
        develop_seconds=developed.seconds,
        unfold_seconds=flattened.seconds,
    )
    settings = {"develop": developed.settings.as_dict(), "unfold": unfold_settings.as_dict()}
    history = {**_prefixed("develop", developed.history), **_prefixed("unfold", flattened.history)}
    return developed.mesh, flattened.flat, figures, settings, history


def _exact_stages(untouched, curves, surface, exact_settings, tell):
    """Exact mode: the constrained solve and its face-by-face layout; as :func:`_kangaroo_stages`."""
    solved = develop_exact(untouched, curves, surface, exact_settings, progress=lambda i, t: tell("exact", i, t))
    figures = dict(
        iterations=solved.iterations,
        converged=bool(solved.converged),
        exact_seconds=solved.seconds,
        crease_report=solved.crease_report,
    )
    return solved.mesh, solved.flat, figures, {"exact": exact_settings.as_dict()}, _prefixed("exact", solved.history)


def fold(
    model,
    divisions=32,
    mode="kangaroo",
    develop_settings=None,
    unfold_settings=None,
    progress=None,
    exact_settings=None,
):
    """Run the pipeline on a model.

    Parameters
    ----------
    model : Model
    divisions : int
        Segments along every crease (N + 1 vertices on an open crease, N on a ring).
    mode : str
        ``"kangaroo"``: the paper's goals and solvers; ``"exact"``: the
        constrained solve of :mod:`compas_curvefold.exact` (exactly
        developable, isometric flat pattern).
    develop_settings : DevelopSettings, optional
    unfold_settings : UnfoldSettings, optional
    progress : callable, optional
        ``progress(stage, i, total)`` while a stage works.
    exact_settings : ExactSettings, optional

    Returns
    -------
    FoldResult
        With ``report`` (DESIGN.md §4 keys, inputs, settings) and ``history``.
    """
    if mode not in MODES:
        raise InputError(f"unknown mode {mode!r}; use one of {', '.join(MODES)}")
    develop_settings = develop_settings or DevelopSettings()
    unfold_settings = unfold_settings or UnfoldSettings()
    clock = time.perf_counter()
    curves = prepare_creases(model.curves)
    untouched = strip_mesh(curves, divisions)
    tell = progress or (lambda stage, i, total: None)
    if mode == "exact":
        stages = _exact_stages(untouched, curves, model.surface, exact_settings or ExactSettings(), tell)
    else:
        stages = _kangaroo_stages(untouched, curves, develop_settings, unfold_settings, tell)
    folded, flat, figures, settings, history = stages
    result = fold_result(folded, flat, curves, model.units)
    result.surface = model.surface
    report = measure(result, baseline=(untouched.vertices, untouched.faces))
    report.update(
        mode=mode,
        **figures,
        seconds=time.perf_counter() - clock,
        divisions=int(divisions),
        curves=len(curves),
        closed=bool(untouched.closed),
        units=model.units,
        model=model.name,
        version=__version__,
        settings=settings,
        found=list(model.found),
    )
    result.report = report
    result.history = history
    return result


def check_output_dir(out_dir):
    """Raise InputError when ``out_dir`` cannot be an output folder."""
    if os.path.exists(out_dir) and not os.path.isdir(out_dir):
        raise InputError(f"output path {out_dir} is a file; give a folder for --out")
    parent = os.path.dirname(os.path.abspath(out_dir))
    if not os.path.isdir(parent):
        raise InputError(f"the folder {parent} does not exist; create it or choose another --out")


def write_outputs(result, out_dir, writers=None):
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
            writer(os.path.join(staging, name), result)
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


def write_report_json(path, result):
    """``report.json``: the metrics, inputs and settings, and the per-iteration history."""
    import json

    with open(path, "w") as f:
        json.dump({**_plain(result.report), "history": result.history}, f, indent=1)


def _plain(value):
    """JSON-ready copies of numpy scalars and arrays inside dicts and lists."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


def _write_result_3dm(path, result):
    from compas_curvefold.io.rhino_result import write_result_3dm

    surface = result.surface.to_nurbs() if result.surface is not None else None
    write_result_3dm(path, result, surface_data=surface)


def _write_svg(path, result):
    from compas_curvefold.io.svg import write_svg

    write_svg(path, result, scale=result.report.get("scale", 1.0))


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

    return {
        "pattern.fold": write_fold,
        "report.json": write_report_json,
        "result.3dm": _write_result_3dm,
        "pattern.svg": _write_svg,
        "pattern.dxf": _write_dxf,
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
    from compas_curvefold.sheets import sheets_summary
    from compas_curvefold.sheets import split_into_sheets
    from compas_curvefold.sheets import write_sheets_dxf
    from compas_curvefold.sheets import write_sheets_svg

    pieces = split_into_sheets(result, sheet_size_mm=sheet_size_mm, scale=scale)
    result.report["sheets"] = sheets_summary(pieces)

    def write(path, _result):
        os.makedirs(path)
        write_sheets_svg(path, pieces)
        write_sheets_dxf(os.path.join(path, "sheets.dxf"), pieces)

    return {"sheets": write}
