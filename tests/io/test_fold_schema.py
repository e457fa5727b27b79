"""``validate`` cannot be fooled (issue #11 §4): forged FOLD files are bad input or fail, never pass."""

import json
import os
import re

import pytest
from helpers.fab_fixtures import cylinder_fold
from helpers.mutations import edited_fold

from compas_curvefold.cli.main import main
from compas_curvefold.io.fold import write_fold


@pytest.fixture(scope="module")
def source(tmp_path_factory):
    path = tmp_path_factory.mktemp("fold") / "pattern.fold"
    write_fold(path, cylinder_fold())
    return path


def _first_edges(document, count):
    for key in list(document):
        if key.startswith("edges_"):
            document[key] = document[key][:count]


def _nested(depth):
    value = 0
    for _ in range(depth):
        value = [value]
    return value


def _set_z(document, value):
    document["file_frames"][0]["vertices_coords"][3][2] = value


FORGED = {
    "frame_classes a number": (lambda d: d.update(frame_classes=5), "frame_classes"),
    "mode a list": (lambda d: d.update({"curvefold:mode": ["exact"]}), "unknown mode"),
    "z = 1e300": (lambda d: _set_z(d, 1e300), "beyond"),
    "z = 1e308": (lambda d: _set_z(d, 1e308), "beyond"),
    "depth 100": (lambda d: d.update({"curvefold:extra": _nested(100)}), "nests"),
    "closed as text": (lambda d: d.update({"curvefold:closed": "false"}), "not true or false"),
    "only 10 edges": (lambda d: _first_edges(d, 10), "edges_vertices lists 10 edges"),
    "a number for an assignment": (lambda d: d["edges_assignment"].__setitem__(0, 7), "not text"),
}


@pytest.mark.parametrize("case", list(FORGED))
def test_a_forged_file_is_bad_input_with_one_line(case, source, tmp_path, capsys):
    edit, words = FORGED[case]
    path = edited_fold(source, tmp_path / "forged.fold", edit)
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1 and words in err, err


def _digits(text):
    return re.sub(r'("vertices_coords": \[\[)[^,]+', lambda m: m.group(1) + "9" * 5000, text, count=1)


def _deep(text):
    return '{"curvefold:extra": ' + "[" * 5000 + "]" * 5000 + ", " + text.lstrip()[1:]


@pytest.mark.parametrize("forge", [_digits, _deep])
def test_5000_digits_or_depth_5000_are_bad_input(forge, source, tmp_path, capsys):
    text = forge(source.read_text())
    assert text != source.read_text() and len(text) > len(source.read_text())
    path = tmp_path / "odd.fold"
    path.write_text(text)
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1 and "Traceback" not in err


def test_a_fifo_is_bad_input_without_blocking(tmp_path, capsys):
    path = tmp_path / "pipe.fold"
    os.mkfifo(path)
    assert main(["validate", str(path)]) == 2
    assert "not a regular file" in capsys.readouterr().err


def _failures(capsys):
    prefix = "limit not met: "
    lines = [line.strip() for line in capsys.readouterr().out.splitlines()]
    return [line[len(prefix) :].split()[0] for line in lines if line.startswith(prefix)]


def test_zeroed_fold_angles_fail_as_a_limit(source, tmp_path, capsys):
    main(["validate", str(source)])
    assert "fold_angle_error_max" not in _failures(capsys)
    path = edited_fold(
        source, tmp_path / "zero.fold", lambda d: d.update(edges_foldAngle=[0.0] * len(d["edges_foldAngle"]))
    )
    assert main(["validate", str(path)]) == 1
    assert "fold_angle_error_max" in _failures(capsys)


def test_without_design_curves_validation_fails_rather_than_skips(source, tmp_path, capsys):
    path = edited_fold(source, tmp_path / "bare.fold", lambda d: d.pop("curvefold:design_curves"))
    assert main(["validate", str(path)]) == 1
    assert "cannot judge fidelity: no design curves" in capsys.readouterr().out


def test_closed_false_reads_as_false(source, tmp_path):
    from compas_curvefold.io.fold import read_fold

    document = json.loads(source.read_text())
    assert document["curvefold:closed"] is False and read_fold(source).closed is False
