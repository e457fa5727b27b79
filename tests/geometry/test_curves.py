"""Crease curves: equal-arc-length division, projection, ordering, orientation, and bad sets."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import settings
from hypothesis import strategies as st

from compas_curvefold.errors import InputError
from compas_curvefold.geometry.curves import CreaseCurve
from compas_curvefold.geometry.curves import CurveSet
from compas_curvefold.geometry.curves import prepare_creases


def wave(y, n=400, amp=0.05):
    x = np.linspace(0.0, 1.0, n)
    return CreaseCurve(np.column_stack([x, y + amp * np.sin(2 * np.pi * x), 0.1 * x**2]), name=f"y={y}")


def ring(r, n=400):
    t = np.linspace(0.0, 2 * np.pi, n)
    t[-1] = 0.0
    return CreaseCurve(np.column_stack([r * np.cos(t), 0.7 * r * np.sin(t), 0.0 * t]), name=f"r={r}")


def test_divide_gives_equal_arc_lengths_and_keeps_the_ends():
    c = wave(0.0, n=4000)
    p = c.divide(16)
    assert len(p) == 17
    assert p[0] == pytest.approx(c.points[0]) and p[-1] == pytest.approx(c.points[-1])
    chords = np.linalg.norm(np.diff(p, axis=0), axis=1)
    assert chords.max() / chords.min() < 1.01


def test_closed_curve_division_does_not_repeat_the_start():
    p = ring(1.0).divide(12)
    assert len(p) == 12
    assert np.linalg.norm(p[0] - p[-1]) > 0.1


@settings(max_examples=25, deadline=None)
@given(st.floats(0.0, 1.0), st.floats(-0.2, 0.2), st.floats(-0.2, 0.2))
def test_closest_point_is_no_farther_than_any_vertex(s, dy, dz):
    c = wave(0.0)
    q = c.at_lengths([s * c.length])[0] + np.array([0.0, dy, dz])
    foot, _ = c.closest(q[None])
    assert np.linalg.norm(foot[0] - q) <= np.linalg.norm(c.points - q, axis=1).min() + 1e-12


def test_curve_set_keeps_each_query_on_its_own_curve():
    a, b = wave(0.0), wave(0.3)
    q = np.array([[0.5, 0.29, 0.0], [0.5, 0.01, 0.0]])
    foot, _ = CurveSet([a, b]).closest(q, [0, 1])
    assert abs(foot[0, 1] - a.closest(q[:1])[0][0, 1]) < 1e-12
    assert foot[1, 1] > 0.2


def test_open_creases_are_ordered_side_by_side_and_oriented_alike():
    rng = np.random.default_rng(3)
    curves = [wave(y) for y in (0.0, 0.2, 0.4, 0.6, 0.8)]
    shuffled = [curves[i].reversed() if rng.random() < 0.5 else curves[i] for i in rng.permutation(5)]
    ordered = prepare_creases(shuffled)
    means = [c.points[:, 1].mean() for c in ordered]
    assert means == sorted(means) or means == sorted(means, reverse=True)
    starts = np.array([c.points[0, 0] for c in ordered])
    assert np.all(starts == starts[0])


def test_rings_are_ordered_outside_in_and_turn_the_same_way():
    rings = [ring(r) for r in (0.4, 1.0, 0.2, 0.7)]
    rings[1] = rings[1].reversed()
    ordered = prepare_creases(rings)
    sizes = [np.ptp(c.points[:, 0]) for c in ordered]
    assert sizes == sorted(sizes, reverse=True)
    turns = [np.sign(c.vector_area()[2]) for c in ordered]
    assert len(set(turns)) == 1


@pytest.mark.parametrize(
    "curves, words",
    [
        (lambda: [wave(0.0)], "at least two"),
        (lambda: [wave(0.0), ring(0.3)], "open"),
        (lambda: [wave(0.0), wave(0.05, amp=0.2)], "cross"),
        (lambda: [wave(0.0), CreaseCurve(np.zeros((5, 3)) + 0.5)], "zero length"),
    ],
)
def test_bad_crease_sets_say_what_is_wrong(curves, words):
    with pytest.raises(InputError, match=words):
        prepare_creases(curves())
