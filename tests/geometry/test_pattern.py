"""Crease pattern families and FlowAlongSrf."""

import numpy as np
import pytest

from compas_curvefold.errors import InputError
from compas_curvefold.geometry.pattern import concentric_arcs
from compas_curvefold.geometry.pattern import concentric_rings
from compas_curvefold.geometry.pattern import crease_pattern
from compas_curvefold.geometry.pattern import flow_along_surface
from compas_curvefold.geometry.pattern import parallel_waves


class Plane:
    """The identity flow target: (u, v) -> (2u, 3v, 0) on a stretched domain."""

    domain = ((0.0, 2.0), (0.0, 3.0))

    def points(self, uv):
        return np.column_stack([uv[:, 0], uv[:, 1], np.zeros(len(uv))])


@pytest.mark.parametrize("family", ["waves", "rings", "arcs"])
def test_families_stay_inside_the_rectangle_and_do_not_touch(family):
    p = crease_pattern(family, 6)
    x0, y0, x1, y1 = p.rectangle
    for c in p.curves:
        assert c[:, 0].min() >= x0 - 1e-12 and c[:, 0].max() <= x1 + 1e-12
        assert c[:, 1].min() >= y0 - 1e-12 and c[:, 1].max() <= y1 + 1e-12
    for a, b in zip(p.curves[:-1], p.curves[1:]):
        assert np.linalg.norm(a[::8, None, :] - b[None, ::8, :], axis=-1).min() > 0.02


def test_rings_are_closed_and_nested():
    p = concentric_rings(count=4, hole=0.3)
    assert p.closed
    assert all(np.allclose(c[0], c[-1]) for c in p.curves)
    radii = [np.ptp(c[:, 0]) for c in p.curves]
    assert radii == sorted(radii, reverse=True)
    assert radii[-1] / radii[0] == pytest.approx(0.3)


def test_flow_maps_the_rectangle_linearly_onto_the_domain():
    p = parallel_waves(count=3, amplitude=0.05, rectangle=(10.0, 20.0, 11.0, 21.0))
    curves = flow_along_surface(p, Plane())
    for c2, c3 in zip(p.curves, curves):
        assert c3.points[:, 0] == pytest.approx(2.0 * (c2[:, 0] - 10.0))
        assert c3.points[:, 1] == pytest.approx(3.0 * (c2[:, 1] - 20.0))


@pytest.mark.parametrize(
    "make, words",
    [
        (lambda: parallel_waves(count=1), "at least 2"),
        (lambda: parallel_waves(count=9, amplitude=0.5), "amplitude"),
        (lambda: concentric_rings(hole=1.5), "hole"),
        (lambda: concentric_arcs(sweep=200), "sweep"),
        (lambda: crease_pattern("zigzag", 4), "unknown"),
    ],
)
def test_bad_pattern_options_say_what_to_change(make, words):
    with pytest.raises(InputError, match=words):
        make()
