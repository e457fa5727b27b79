"""The Kangaroo-mode pipeline on real .3dm cases: the limits of the pipeline issue.

Each case is written as a .3dm file with rhino3dm, read back through the same
reader as ``curvefold run``, folded at the default settings and measured.
"""

import numpy as np
import pytest

from compas_curvefold.io.fold import read_fold
from compas_curvefold.io.fold import validate_fold
from compas_curvefold.io.fold import write_fold
from compas_curvefold.io.rhino.write import write_case_3dm
from compas_curvefold.metrics.limits import check_limits
from compas_curvefold.pipeline.fold import fold
from compas_curvefold.pipeline.model import model_from_3dm

CASES = ["hypar-waves", "saddle-waves", "bump-rings", "bump-arcs", "saddle-bump-arcs", "cylinder-waves"]
DIVISIONS = 24


@pytest.fixture(scope="module", params=CASES)
def folded(request, tmp_path_factory):
    path = tmp_path_factory.mktemp(request.param) / f"{request.param}.3dm"
    write_case_3dm(request.param, str(path))
    model = model_from_3dm(str(path))
    return request.param, model, fold(model, divisions=DIVISIONS, mode="kangaroo")


def test_every_limit_of_the_kangaroo_mode_is_met(folded):
    name, _, result = folded
    assert check_limits(result.report, "kangaroo") == [], name


def test_planarize_did_its_work_against_the_untouched_mesh(folded):
    _, _, result = folded
    report = result.report
    assert report["planarity_gain"] >= 3.0
    assert report["baseline_planarity_max"] > report["planarity_max"]
    assert report["baseline_angle_defect_total"] > 0.0 or report["angle_defect_total"] < 1e-4


def test_flat_pattern_is_two_dimensional_counter_clockwise_and_isometric_to_3_percent(folded):
    _, _, result = folded
    assert result.flat.shape[1] == 2
    assert result.report["flat_clockwise_faces"] == 0
    assert result.report["flat_overlaps"] == 0
    assert result.report["edge_length_drift_max"] <= 0.03


def test_mountain_valley_follow_the_fold_angle_signs(folded):
    _, _, result = folded
    inner = result.edge_kind != "boundary"
    assert set(result.assignment[~inner]) == {"B"}
    signs = np.sign(result.fold_angle[inner])
    flat = (result.edge_kind[inner] == "crease") & (np.abs(result.fold_angle[inner]) < 0.5)
    assert np.all((result.assignment[inner] == "F") == flat)  # a sense below 0.5 degrees is noise (DESIGN §3)
    assert np.all((result.assignment[inner] == "V") == ((signs > 0) & ~flat))
    assert np.all((result.assignment[inner] == "M") == ((signs < 0) & ~flat))


def test_mesh_spans_the_creases_in_order(folded):
    _, model, result = folded
    assert len(result.design_curves) == len(model.curves)
    npc = result.report["divisions"] + (0 if result.closed else 1)
    assert result.report["vertices"] == len(model.curves) * npc


def test_fold_file_round_trips_and_validates_to_the_same_figures(folded, tmp_path):
    _, _, result = folded
    path = tmp_path / "pattern.fold"
    write_fold(str(path), result)
    back = read_fold(str(path))
    assert np.array_equal(back.folded, result.folded)
    assert np.array_equal(back.flat, result.flat)
    report, failures = validate_fold(str(path))
    assert failures == []
    for key in ("planarity_max", "angle_defect_max", "edge_length_drift_max", "crease_deviation_max"):
        assert report[key] == pytest.approx(result.report[key], rel=1e-9, abs=1e-15)


def test_history_records_the_angle_sums_approaching_two_pi(folded):
    _, _, result = folded
    h = result.history
    assert len(h["develop:angle_defect_max"]) == len(h["develop:iteration"]) > 10
    assert h["develop:planarity_max"][-1] < h["develop:planarity_max"][0]
    assert h["develop:residual:Planarize"][-1] < h["develop:residual:Planarize"][0]
