"""Generation: Planarize ramps up, creases stay on their curves, settings are checked."""

import numpy as np
import pytest

from compas_curvefold.errors import InputError
from compas_curvefold.geometry.curves import prepare_creases
from compas_curvefold.kangaroo.develop import DevelopSettings
from compas_curvefold.kangaroo.develop import develop
from compas_curvefold.mesh.strip import strip_mesh
from compas_curvefold.metrics.fidelity import crease_deviation
from compas_curvefold.metrics.measures import face_planarity
from compas_curvefold.pipeline.cases import case_model


@pytest.fixture(scope="module")
def saddle_strips():
    curves = prepare_creases(case_model("saddle-waves").curves)
    return curves, strip_mesh(curves, 12)


def test_planarize_gains_on_the_untouched_mesh_and_creases_stay_close(saddle_strips):
    curves, mesh = saddle_strips
    result = develop(mesh, curves, DevelopSettings(iterations=1500))
    before = face_planarity(mesh.vertices, mesh.faces).max()
    after = face_planarity(result.mesh.vertices, mesh.faces).max()
    assert before / after > 3.0
    diagonal = np.linalg.norm(np.ptp(mesh.vertices, axis=0))
    assert crease_deviation(result.mesh.vertices, [c.points for c in curves], diagonal)[0] < 0.005
    # anchors: the ends of every crease did not move
    ends = mesh.end_vertices()
    assert np.abs(result.mesh.vertices[ends] - mesh.vertices[ends]).max() < 1e-3 * diagonal


def test_fewer_iterations_do_less(saddle_strips):
    curves, mesh = saddle_strips
    short = develop(mesh, curves, DevelopSettings(iterations=100))
    long = develop(mesh, curves, DevelopSettings(iterations=1500))
    assert face_planarity(long.mesh.vertices, mesh.faces).max() < face_planarity(short.mesh.vertices, mesh.faces).max()


def test_default_planarize_strength_scales_with_the_divisions():
    s = DevelopSettings()
    assert s.resolved(32).planarize_end == pytest.approx(3000.0)
    assert s.resolved(64).planarize_end == pytest.approx(12000.0)
    assert DevelopSettings(planarize_end=5.0).resolved(64).planarize_end == 5.0


@pytest.mark.parametrize("field, value", [("iterations", 0), ("on_curve", -1.0), ("damping", 1.5)])
def test_bad_settings_are_refused(field, value):
    with pytest.raises(InputError):
        DevelopSettings(**{field: value}).resolved(16).check()


def test_a_solve_that_starts_collapsing_quads_keeps_its_last_sound_state():
    """On arcs across a saddle Planarize at full strength slides crease vertices together; the result stops short."""
    from compas_curvefold.geometry.pattern import concentric_arcs
    from compas_curvefold.geometry.surfaces import HyparSurface
    from compas_curvefold.kangaroo.develop import crossed_quads
    from compas_curvefold.metrics.measures import angle_defects
    from compas_curvefold.pipeline.model import model_from_pattern

    model = model_from_pattern(HyparSurface(1.0, 0.1, form="saddle"), concentric_arcs(count=6))
    curves = prepare_creases(model.curves)
    mesh = strip_mesh(curves, 32)
    result = develop(mesh, curves, DevelopSettings())
    x = result.mesh.vertices
    assert np.all(np.isfinite(x)) and crossed_quads(x, mesh.faces) == 0
    assert np.nanmax(angle_defects(x, mesh.faces)) < 0.05
    assert result.kept_iteration is not None and result.kept_iteration <= result.iterations
    kept = result.history["iteration"].index(result.kept_iteration)
    assert result.history["crossed_quads"][kept] == 0
