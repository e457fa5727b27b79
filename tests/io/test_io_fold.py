"""FOLD 1.2 writer and reader: layout, exact round trip, re-validation and bad files.

The exactly developable reflection fold of ``test_metrics`` is the reference
result.  An independent consumer, Rabbit Ear (npm ``rabbit-ear@0.9.32``),
refolds the written crease pattern from its fold angles when node and npm are
available.
"""

import json
import os

import numpy as np
import pytest
from helpers.references import cylinder_result
from helpers.references import reflected_result
from helpers.refolding import kabsch_residual
from helpers.refolding import refold

from compas_curvefold import __version__
from compas_curvefold import metrics
from compas_curvefold.errors import InputError
from compas_curvefold.io.fold import read_fold
from compas_curvefold.io.fold import validate_fold
from compas_curvefold.io.fold import write_fold

ARRAYS = ["folded", "flat", "faces", "edges", "edge_kind", "fold_angle", "assignment", "edge_curve"]


@pytest.fixture
def result():
    result = reflected_result()
    result.report = {"mode": "exact", "iterations": 0, "converged": True, "seconds": 0.25, "note": [1, 2.5]}
    return result


@pytest.fixture
def written(tmp_path, result):
    path = tmp_path / "pattern.fold"
    write_fold(path, result)
    return path


def test_round_trip_preserves_every_array_exactly(written, result):
    back = read_fold(written)
    for name in ARRAYS:
        original, read = np.asarray(getattr(result, name)), getattr(back, name)
        assert read.shape == original.shape, name
        assert np.array_equal(read, original), name
        assert read.dtype.kind == original.dtype.kind or {read.dtype.kind, original.dtype.kind} <= {"i", "u"}, name
    assert len(back.design_curves) == len(result.design_curves)
    for read, original in zip(back.design_curves, result.design_curves):
        assert np.array_equal(read, original)
    assert back.closed == result.closed and back.units == result.units
    assert back.report == result.report


def test_round_trip_of_irrational_floats_is_bitwise(tmp_path, result):
    result.folded = result.folded * np.pi / 3.0 + 1e-7 / 3.0
    path = tmp_path / "p.fold"
    write_fold(path, result)
    assert np.array_equal(read_fold(path).folded, result.folded)


def test_written_file_is_fold_json_with_the_folded_frame(written, result):
    document = json.loads(written.read_text())
    assert document["file_spec"] == 1.2
    assert document["file_creator"] == f"compas_curvefold {__version__}"
    assert document["file_classes"] == ["singleModel"]
    assert document["frame_classes"] == ["creasePattern"]
    assert {"2D", "manifold", "orientable", "noCuts", "noJoins"} <= set(document["frame_attributes"])
    assert document["frame_unit"] == "m"
    assert all(len(xy) == 2 for xy in document["vertices_coords"])
    n, e = len(result.folded), len(result.edges)
    assert len(document["vertices_coords"]) == n
    assert len(document["faces_vertices"]) == len(result.faces)
    for key in (
        "edges_vertices",
        "edges_assignment",
        "edges_foldAngle",
        "edges_curvefold:kind",
        "edges_curvefold:curve",
    ):
        assert len(document[key]) == e, key
    assert set(document["edges_assignment"]) <= {"B", "M", "V", "F"}
    for assignment, angle in zip(document["edges_assignment"], document["edges_foldAngle"]):
        assert (assignment == "V") == (angle > 0) and (assignment == "M") == (angle < 0)
    (frame,) = document["file_frames"]
    assert frame["frame_classes"] == ["foldedForm"]
    assert "3D" in frame["frame_attributes"]
    assert frame["frame_parent"] == 0 and frame["frame_inherit"] is True
    assert np.array_equal(np.array(frame["vertices_coords"]), result.folded)
    assert document["curvefold:closed"] is False and document["curvefold:mode"] == "exact"
    assert len(document["curvefold:design_curves"]) == 3
    assert document["curvefold:report"] == result.report


def test_faces_are_counter_clockwise_in_the_file(written):
    document = json.loads(written.read_text())
    flat = np.array(document["vertices_coords"])
    assert metrics.clockwise_faces(flat, np.array(document["faces_vertices"])) == 0


@pytest.mark.parametrize("units, frame_unit", [("Millimeters", "mm"), ("Inches", "in"), ("Feet", "unit")])
def test_frame_unit_and_units_round_trip(tmp_path, result, units, frame_unit):
    result.units = units
    path = tmp_path / "u.fold"
    write_fold(path, result)
    assert json.loads(path.read_text())["frame_unit"] == frame_unit
    assert read_fold(path).units == units


def test_report_values_are_made_json_safe(tmp_path, result):
    result.report = {"a": np.float64(1.5), "b": np.int64(3), "c": float("nan"), "d": np.array([1.0, 2.0])}
    path = tmp_path / "r.fold"
    write_fold(path, result)
    assert json.loads(path.read_text())["curvefold:report"] == {"a": 1.5, "b": 3, "c": None, "d": [1.0, 2.0]}


def test_write_is_atomic_and_leaves_no_temporary_files(tmp_path, result):
    path = tmp_path / "pattern.fold"
    write_fold(path, result)
    before = path.read_bytes()
    result.folded = result.folded.copy()
    result.folded[0, 0] = np.nan
    with pytest.raises(ValueError):
        write_fold(path, result)
    assert path.read_bytes() == before
    assert sorted(os.listdir(tmp_path)) == ["pattern.fold"]


def test_validate_fold_agrees_with_measure(written, result):
    report, failures = validate_fold(written)
    expected = metrics.measure(result, metrics.untouched_baseline(result))
    assert report["mode"] == "exact"
    assert {key: value for key, value in report.items() if key != "mode"} == expected
    assert [line.split()[0] for line in failures] == ["surface_gain_rms"]  # the reference has no target surface
    assert report["planarity_gain"] > 3


def test_validate_fold_judges_by_the_stored_mode(tmp_path, result):
    rng = np.random.default_rng(11)
    result.folded = result.folded + rng.normal(scale=2e-4, size=result.folded.shape)
    path = tmp_path / "noisy.fold"
    write_fold(path, result)
    _, failures = validate_fold(path)
    assert any(line.startswith("planarity_max ") for line in failures)
    assert any(line.startswith("edge_length_drift_max ") for line in failures)
    document = json.loads(path.read_text())
    document["curvefold:mode"] = None
    path.write_text(json.dumps(document))
    report, failures = validate_fold(path)
    assert report["mode"] == "kangaroo"
    assert not any(line.startswith("planarity_max ") for line in failures)


def test_validate_rebuilds_the_baseline_from_design_curves(tmp_path):
    result = cylinder_result()
    path = tmp_path / "cyl.fold"
    write_fold(path, result)
    report, _ = validate_fold(path)
    points, faces = metrics.untouched_baseline(result)
    assert report["baseline_planarity_max"] == pytest.approx(metrics.face_planarity(points, faces).max())
    document = json.loads(path.read_text())
    del document["curvefold:design_curves"]
    path.write_text(json.dumps(document))
    report, _ = validate_fold(path)
    assert "planarity_gain" not in report and report["crease_deviation_max"] is None


def foreign_document(result):
    """A FOLD file as another tool might write it: two frames, no custom keys, no fold angles."""
    return {
        "file_spec": 1.1,
        "vertices_coords": result.flat.tolist(),
        "faces_vertices": result.faces.tolist(),
        "edges_vertices": result.edges.tolist(),
        "frame_classes": ["creasePattern"],
        "frame_unit": "mm",
        "file_frames": [
            {"frame_classes": ["foldedForm"], "frame_inherit": True, "vertices_coords": result.folded.tolist()}
        ],
    }


def test_foreign_file_gets_sensible_defaults(tmp_path, result):
    path = tmp_path / "foreign.fold"
    path.write_text(json.dumps(foreign_document(result)))
    back = read_fold(path)
    assert np.allclose(back.fold_angle, result.fold_angle, atol=1e-9)
    boundary = result.edge_kind == "boundary"
    assert np.all(back.assignment[boundary] == "B")
    assert np.all((back.assignment[~boundary] == "V") == (result.fold_angle[~boundary] > 0))
    assert np.all(back.edge_kind[boundary] == "boundary") and np.all(back.edge_kind[~boundary] == "crease")
    assert np.all(back.edge_curve == -1) and back.design_curves == [] and back.units == "Millimeters"
    report, failures = validate_fold(path)
    # without design curves nothing can be judged against the design: the file never passes
    assert report["mode"] == "kangaroo" and "design_coverage_max" in [line.split()[0] for line in failures]
    assert "cannot judge fidelity: no design curves (curvefold:design_curves is missing or empty)" in failures


def test_foreign_assignments_set_the_kinds(tmp_path, result):
    document = foreign_document(result)
    document["edges_assignment"] = [{"boundary": "B", "crease": "V", "ruling": "F"}[k] for k in result.edge_kind]
    path = tmp_path / "foreign.fold"
    path.write_text(json.dumps(document))
    back = read_fold(path)
    assert np.array_equal(back.edge_kind, result.edge_kind)
    assert np.array_equal(back.assignment, document["edges_assignment"])


def corrupt(document, how):
    """A broken copy of a FOLD document."""
    document = json.loads(json.dumps(document))
    if how == "no folded frame":
        del document["file_frames"]
    elif how == "no faces":
        del document["faces_vertices"]
    elif how == "no coords":
        del document["vertices_coords"]
    elif how == "bad index":
        document["edges_vertices"][3][1] = len(document["vertices_coords"]) + 5
    elif how == "ragged faces":
        document["faces_vertices"][0] = document["faces_vertices"][0][:3]
    elif how == "short angles":
        document["edges_foldAngle"] = document["edges_foldAngle"][:-1]
    elif how == "text coords":
        document["file_frames"][0]["vertices_coords"][2] = ["a", "b", "c"]
    elif how == "vertex count":
        document["file_frames"][0]["vertices_coords"].pop()
    elif how == "bad curve":
        document["curvefold:design_curves"][1] = [[0.0, 1.0]]
    return document


@pytest.mark.parametrize(
    "how",
    [
        "no folded frame",
        "no faces",
        "no coords",
        "bad index",
        "ragged faces",
        "short angles",
        "text coords",
        "vertex count",
        "bad curve",
    ],
)
def test_corrupted_document_is_input_error(tmp_path, written, how):
    path = tmp_path / "bad.fold"
    path.write_text(json.dumps(corrupt(json.loads(written.read_text()), how)))
    with pytest.raises(InputError) as caught:
        read_fold(path)
    assert "\n" not in str(caught.value) and "; " in str(caught.value)
    with pytest.raises(InputError):
        validate_fold(path)


@pytest.mark.parametrize("content", ["", "{not json", '{"vertices_coords": [[0, 0]', "[1, 2, 3]", b"\xff\xfe\x00"])
def test_unreadable_file_is_input_error(tmp_path, content):
    path = tmp_path / "bad.fold"
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content)
    with pytest.raises(InputError) as caught:
        read_fold(path)
    assert "\n" not in str(caught.value)


def test_missing_file_and_folder_are_input_errors(tmp_path):
    for path in (tmp_path / "absent.fold", tmp_path):
        with pytest.raises(InputError, match="cannot read"):
            read_fold(path)


def test_unknown_mode_is_input_error(tmp_path, written):
    document = json.loads(written.read_text())
    document["curvefold:mode"] = "magic"
    written.write_text(json.dumps(document))
    with pytest.raises(InputError, match="unknown mode"):
        validate_fold(written)


# --------------------------------------------------------------------------- independent consumer


@pytest.mark.parametrize("build", [reflected_result, cylinder_result])
def test_rabbit_ear_refolds_the_pattern_to_the_folded_frame(rabbit_ear, tmp_path, build):
    result = build()
    path = tmp_path / "pattern.fold"
    write_fold(path, result)
    refolded = refold(rabbit_ear, path)
    assert refolded.shape == result.folded.shape
    assert kabsch_residual(refolded, result.folded) < 1e-9 * result.diagonal


def test_rabbit_ear_sees_flipped_signs(rabbit_ear, tmp_path):
    result = reflected_result()
    result.fold_angle = -result.fold_angle
    path = tmp_path / "flipped.fold"
    write_fold(path, result)
    assert kabsch_residual(refold(rabbit_ear, path), result.folded) > 1e-2 * result.diagonal
