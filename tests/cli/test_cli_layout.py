"""``curvefold layout``: a layout from a surface alone, written as a .3dm that folds where it is drawn."""

import os

import numpy as np
import pytest
import rhino3dm

from compas_curvefold.cli.main import main
from compas_curvefold.geometry import pattern as patterns
from compas_curvefold.geometry.foldability import check_design
from compas_curvefold.geometry.layout import LayoutSettings
from compas_curvefold.io.rhino.write import write_model_3dm
from compas_curvefold.pipeline.cases import strong_hypar
from compas_curvefold.pipeline.fold import fold
from compas_curvefold.pipeline.layout import generate_layout
from compas_curvefold.pipeline.model import model_from_3dm
from compas_curvefold.pipeline.model import model_from_pattern


@pytest.fixture(scope="module")
def strong_hypar_layout():
    """The generated layout of the strong hypar (z = 0.3 a b, 9.8 % off its plane) at 16 divisions."""
    return generate_layout(strong_hypar(), divisions=16)


def test_the_layout_file_holds_the_surface_and_the_curves(tmp_path):
    out = tmp_path / "design.3dm"
    code = main(["layout", "--case", "hypar-strong-arcs", "--divisions", "8", "--creases", "4", "--out", str(out)])
    assert code in (0, 1)  # 1: a limit failed, said on the last line, the file written
    model = rhino3dm.File3dm.Read(str(out))
    layers = {layer.Index: layer.Name for layer in model.Layers}
    kinds = sorted((layers[o.Attributes.LayerIndex], type(o.Geometry).__name__) for o in model.Objects)
    assert kinds.count(("creases", "NurbsCurve")) == 6 and ("surface", "NurbsSurface") in kinds


def test_the_layout_folds_exactly_where_it_is_drawn(strong_hypar_layout):
    model = strong_hypar_layout.model
    assert len(model.curves) == 10  # two sheet edges and eight creases
    report = fold(model, divisions=16, mode="exact").report
    assert report["planarity_max"] <= 1e-10 and report["angle_defect_max"] <= 1e-10
    assert report["crease_fold_median_min"] >= 4.5  # every crease folds: not a flat sheet
    assert report["fidelity_gain_rms"] >= 100  # the fold finds the pleat where the creases are drawn
    assert report["crease_deviation_max"] <= 0.005
    assert report["surface_gain_rms"] >= 2.0  # twice as close to the target as a flat sheet
    assert report["ruling_min_ratio"] >= 0.5 and report["self_intersections"] == 0


def test_check_reports_the_layout_foldable_in_place_with_the_folds_of_its_fold(strong_hypar_layout, tmp_path, capsys):
    """Its strips are planar to 5e-4 rad (creases near the hypar's straight asymptotic lines): no spurious rulings."""
    path = tmp_path / "design.3dm"
    write_model_3dm(path, strong_hypar_layout.model)
    assert main(["check", str(path)]) == 0
    assert capsys.readouterr().out.strip().splitlines()[-1] == "foldable in place"
    model = model_from_3dm(path)
    report = check_design(model.curves, model.surface)
    assert report.alternates and all(s.ruling_share == 1.0 and not s.crossings for s in report.strips)
    folds = fold(model, divisions=16, mode="exact").report["crease_folds"]
    assert len(folds) == len(report.creases) == 8
    for crease, folded in zip(report.creases, folds):
        assert crease.in_place_min >= 5.0  # a real pleat: not a flat sheet
        assert crease.in_place_median == pytest.approx(folded["median"], abs=0.5)


def test_no_strip_of_the_layout_pinches(strong_hypar_layout):
    """Every ruling of the folded layout keeps at least 0.4 of the traced spacing (no wedge-shaped strips)."""
    generated = strong_hypar_layout
    result = fold(generated.model, divisions=16, mode="exact")
    rows = np.arange(len(result.folded)).reshape(len(generated.model.curves), -1)
    rulings = np.linalg.norm(result.flat[rows[1:]] - result.flat[rows[:-1]], axis=2)
    assert rulings.min() >= 0.4 * generated.traced.spacing


def test_the_console_ends_with_the_limits_verdict(capsys, tmp_path):
    out = tmp_path / "again.3dm"
    code = main(["layout", "--case", "hypar-strong-arcs", "--divisions", "8", "--creases", "4", "--out", str(out)])
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0].startswith("tracing 4 creases (auto family)")
    assert ("all limits met" if code == 0 else "limits not met: ") in lines[-1]
    assert out.exists()


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--creases", "0"], "too small"),
        (["--family", "spiral"], "invalid choice"),
        (["--fold", "120"], "fold angle between 0 and 90"),
    ],
)
def test_bad_input_exits_2_with_one_line_and_writes_nothing(tmp_path, capsys, extra, message):
    out = tmp_path / "design.3dm"
    code = main(["layout", "--case", "hypar-strong-arcs", "--out", str(out)] + extra)
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and message in err[0]
    assert not out.exists() and os.listdir(tmp_path) == []


def test_a_refinement_that_leaves_crossing_creases_writes_nothing(tmp_path, capsys):
    """Sixteen asymptotic creases on the strongly curved freeform saddle: no exact pleat, and no design to write."""
    from compas_curvefold.geometry.surfaces import saddle
    from compas_curvefold.io.rhino.write import write_model

    target = tmp_path / "saddle.3dm"
    write_model(target, saddle(1.0, 0.3).to_nurbs(), [], units="Meters", as_brep=True)
    out = tmp_path / "design.3dm"
    code = main(["layout", str(target), "--creases", "16", "--family", "asymptotic", "--out", str(out), "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "did not refine into an exact pleat" in err[0] and "cross" in err[0]
    assert not out.exists()


def test_an_existing_file_is_kept_unless_forced(tmp_path, capsys):
    out = tmp_path / "design.3dm"
    out.write_bytes(b"mine")
    code = main(["layout", "--case", "hypar-strong-arcs", "--out", str(out), "--creases", "2"])
    assert code == 2 and "--force" in capsys.readouterr().err
    assert out.read_bytes() == b"mine"


def test_the_layout_folds_closer_to_its_creases_than_drawn_arcs(strong_hypar_layout):
    """Ten drawn arcs (eight creases) on the same hypar: the fold must move them, not the layout's."""
    arcs = model_from_pattern(strong_hypar(), patterns.concentric_arcs(count=10, sweep=40.0), name="arcs")
    drawn = fold(arcs, divisions=16, mode="exact").report
    generated = fold(strong_hypar_layout.model, divisions=16, mode="exact").report
    assert np.isfinite(drawn["fidelity_gain_rms"])
    assert generated["fidelity_gain_rms"] > 10 * drawn["fidelity_gain_rms"]


def test_the_command_offers_the_library_s_families_directions_and_defaults():
    from compas_curvefold.cli import layout as command
    from compas_curvefold.cli.main import _build_parser
    from compas_curvefold.geometry import layout

    assert command.FAMILIES == layout.FAMILIES and command.DIRECTIONS == layout.DIRECTIONS
    args = _build_parser().parse_args(["layout", "x.3dm"])
    defaults = layout.LayoutSettings()
    for name in ("creases", "family", "angle", "fold", "direction", "turn"):
        assert getattr(args, name) == getattr(defaults, name)


def test_a_pleat_of_24_creases_follows_the_strong_hypar_ten_times_closer_than_a_flat_sheet():
    """The issue's figure: every exact limit, every crease folded, the sheet >= 10x closer to the target."""
    generated = generate_layout(strong_hypar(), LayoutSettings(creases=24), divisions=32)
    assert generated.traced.settings.family == "asymptotic"
    report = fold(generated.model, divisions=32, mode="exact").report
    assert report["limits_failed"] == []
    assert report["planarity_max"] <= 1e-10 and report["angle_defect_max"] <= 1e-10
    assert report["crease_fold_median_min"] >= 5.0 and report["ruling_min_ratio"] >= 0.5
    assert report["surface_gain_rms"] >= 10.0


def test_a_pleat_follows_a_skewed_freeform_saddle_three_times_closer_than_a_flat_sheet():
    """Another K < 0 target, 8.8 % off its plane: sixteen asymptotic creases meet every exact limit."""
    from compas_curvefold.geometry.foldability import curvedness
    from compas_curvefold.geometry.surfaces import SampleGrid
    from compas_curvefold.geometry.surfaces import saddle

    target = saddle(1.0, 0.15)
    assert curvedness([SampleGrid(target.points, target.domain, (33, 33)).points]) >= 0.08
    generated = generate_layout(target, LayoutSettings(creases=16), divisions=32)
    report = fold(generated.model, divisions=32, mode="exact").report
    assert report["limits_failed"] == [] and report["surface_gain_rms"] >= 3.0
    assert report["crease_fold_median_min"] >= 5.0


def test_a_pleat_of_twelve_creases_folds_where_it_is_drawn():
    """Narrow strips: their coarse strip mesh is slivers, and no shallow start reaches the constraints."""
    generated = generate_layout(strong_hypar(), LayoutSettings(creases=12), divisions=32)
    assert generated.solved.converged
    report = fold(generated.model, divisions=32, mode="exact").report
    assert report["limits_failed"] == [] and report["fidelity_gain_rms"] >= 100


def test_the_advice_on_creases_follows_the_measured_trend():
    from compas_curvefold.cli.layout import closer_advice

    assert "about 19 creases (--creases 19)" in closer_advice(4.7, 8)  # 10 / 4.7 x 9 strips = 19.1 -> 20 strips
    assert closer_advice(12.3, 24) is None and closer_advice(None, 8) is None and closer_advice(0.0, 8) is None


def test_a_target_read_from_a_3dm_file_in_millimetres(tmp_path, capsys):
    """``curvefold layout target.3dm``: a surface alone, saved as a Brep in millimetres, gives a layout in mm."""
    from compas_curvefold.geometry.surfaces import HyparSurface
    from compas_curvefold.io.rhino.write import write_model
    from compas_curvefold.pipeline.model import model_from_3dm

    target = tmp_path / "target.3dm"
    write_model(target, HyparSurface(600.0, 180.0, "corners").to_nurbs(), [], units="Millimeters", as_brep=True)
    before = target.read_bytes()
    out = tmp_path / "design.3dm"
    code = main(["layout", str(target), "--creases", "4", "--divisions", "8", "--out", str(out), "--quiet"])
    assert code in (0, 1) and target.read_bytes() == before  # the input is never modified
    model = model_from_3dm(str(out))
    assert model.units == "Millimeters" and len(model.curves) == 6
    assert 400.0 < max(np.ptp(np.concatenate([c.points for c in model.curves]), axis=0)[:2]) < 700.0
    assert "limits" in capsys.readouterr().out.splitlines()[-1]


def test_the_written_creases_smooth_the_pleats_ripple_without_leaving_it():
    """On the 8.8 % saddle with 16 creases the solve's polylines ripple with its coarse level's vertices.

    Splines through them made the check read crossing rulings into every strip;
    the written smoothing splines stay within 2e-4 of the diagonal of the
    polylines and read as foldable in place, with the fold of the solve.
    """
    from compas_curvefold.geometry.surfaces import saddle
    from compas_curvefold.mesh.topology import crease_edges
    from compas_curvefold.mesh.topology import crease_hinges
    from compas_curvefold.metrics.measures import dihedral_angles

    generated = generate_layout(saddle(1.0, 0.15), LayoutSettings(creases=16), divisions=32)
    mesh = generated.solved.mesh
    polylines = mesh.vertices[mesh.rows]
    diagonal = np.linalg.norm(np.ptp(mesh.vertices, axis=0))
    for curve, polyline in zip(generated.model.curves, polylines):
        a, b = curve.points[:-1], curve.points[1:]  # the written curve's dense polyline
        t = np.einsum("pij,ij->pi", polyline[:, None] - a, b - a) / np.einsum("ij,ij->i", b - a, b - a)
        feet = a + np.clip(t, 0.0, 1.0)[..., None] * (b - a)
        assert np.linalg.norm(polyline[:, None] - feet, axis=2).min(axis=1).max() <= 2e-4 * diagonal
    report = check_design(generated.model.curves, generated.model.surface)
    assert report.foldable_in_place and not any(s.crossings for s in report.strips)
    angle, _ = dihedral_angles(mesh.vertices, *crease_hinges(mesh))
    curve = np.asarray(mesh.edge_curve)[crease_edges(mesh)]
    for crease in report.creases:
        folded = np.degrees(np.median(np.abs(angle[curve == crease.index])))
        assert crease.in_place_median == pytest.approx(folded, abs=0.5)
