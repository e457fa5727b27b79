"""``curvefold check``: what a design asks of a fold, before solving, from a file or a built-in case."""

import pytest

from compas_curvefold.cli.main import main
from compas_curvefold.pipeline.cases import case_path


def last_line(capsys):
    return capsys.readouterr().out.strip().splitlines()[-1]


def test_the_known_exact_fold_is_foldable_in_place(capsys):
    assert main(["check", case_path("reflected-pleat")]) == 0
    assert last_line(capsys) == "foldable in place"


def test_waves_on_a_hypar_cannot_fold_and_the_check_says_which(capsys):
    assert main(["check", "--case", "hypar-waves"]) == 1
    assert last_line(capsys) == "not foldable: creases 1, 2, 3, 4, 5 cannot fold"


def test_drawn_arcs_on_the_strong_hypar_fold_only_off_their_curves(capsys):
    assert main(["check", "--case", "hypar-strong-arcs"]) == 0
    out = capsys.readouterr().out
    assert out.strip().splitlines()[-1].startswith("foldable, not where drawn")
    assert "advice: no developable strip joins creases" in out


@pytest.mark.parametrize("argv", [["check"], ["check", "missing.3dm"], ["check", "--case", "nope"]])
def test_bad_input_is_one_line_exit_2(argv, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1
