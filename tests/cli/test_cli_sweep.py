"""``curvefold sweep``: a ranked CSV, a gallery with thumbnails, the best run's folder; bad input exits 2."""

import base64
import csv
import json

import pytest

from compas_curvefold.cli.main import main
from compas_curvefold.io.rhino.write import write_case_3dm

SMALL = ["--divisions", "4", "--param", "iterations=60", "--param", "unfold_iterations=100"]


@pytest.fixture(scope="module")
def case_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("sweep") / "hypar_arcs.3dm"
    write_case_3dm("hypar-arcs", path)
    return path


def test_a_serial_grid_sweep_writes_the_table_the_gallery_and_the_best_folder(case_file, tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["sweep", str(case_file), "--serial", "--out", str(out), *SMALL, "--param", "planarize=30,300"]
    code = main([*argv, "--param", "on_curve=1,4,nan"])
    assert code == 2 and capsys.readouterr().err.startswith("error: ")
    code = main(argv)
    printed = capsys.readouterr().out
    assert code in (0, 1) and "runs in" in printed
    with open(out / "sweep.csv", newline="") as stream:
        rows = list(csv.DictReader(stream))
    assert [int(row["rank"]) for row in rows] == [1, 2, 3]
    assert {row["run"] for row in rows} == {"0", "1", "2"}
    assert {row["planarize"] for row in rows} == {"", "30.0", "300.0"}
    assert all(row["planarity_gain"] for row in rows)
    page = (out / "gallery.html").read_text()
    thumbnails = page.count("data:image/png;base64,")
    assert thumbnails == sum(1 for row in rows if not row["error"]) and thumbnails >= 1
    first = page.split("data:image/png;base64,")[1].split('"')[0]
    assert base64.b64decode(first)[:8] == b"\x89PNG\r\n\x1a\n"
    report = json.loads((out / "best" / "report.json").read_text())
    best = rows[0]
    assert report["planarity_gain"] == pytest.approx(float(best["planarity_gain"]))
    assert (out / "best" / "pattern.fold").exists() and (out / "best" / "report.html").exists()
    if code == 1:
        assert "no run met every Kangaroo limit" in printed and "met by" in printed


@pytest.mark.parametrize(
    "extra, words",
    [
        (["--param", "stiffness=1,2"], "unknown sweep parameter"),
        (["--param", "planarize=10:100"], "range"),
        (["--samples", "0"], "too small"),
        (["--serial", "--scheduler", "tcp://127.0.0.1:8786"], "exclude"),
    ],
)
def test_bad_sweep_options_get_one_line_exit_2_and_nothing_written(case_file, tmp_path, capsys, extra, words):
    out = tmp_path / "out"
    assert main(["sweep", str(case_file), "--out", str(out), *extra]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and words in err and "; " in err and "\n" not in err
    assert not out.exists()


def test_a_missing_model_is_bad_input(tmp_path, capsys):
    assert main(["sweep", str(tmp_path / "none.3dm"), "--serial"]) == 2
    assert capsys.readouterr().err.startswith("error: ")
