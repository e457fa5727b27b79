"""The flat layout of a folded mesh: face by face, then refined on the lengths of every edge and diagonal."""

import numpy as np

from compas_curvefold import metrics
from compas_curvefold.mesh import topology
from compas_curvefold.mesh.layout import lay_out_faces
from compas_curvefold.mesh.layout import refine_layout


def thin_grid(rows, columns, radius):
    """Long, thin quads (0.15 by 0.5 / columns on average, as strip quads) round a cylinder of axis y."""
    rng = np.random.default_rng(2)
    u = np.cumsum(rng.uniform(0.5, 1.5, columns)) * 0.5 / columns
    v = np.cumsum(rng.uniform(0.1, 0.2, rows))
    uu, vv = np.meshgrid(u, v)
    points = np.column_stack([radius * np.sin(uu.ravel() / radius), vv.ravel(), radius * np.cos(uu.ravel() / radius)])
    index = np.arange(rows * columns).reshape(rows, columns)
    faces = np.stack([index[:-1, :-1], index[:-1, 1:], index[1:, 1:], index[1:, :-1]], axis=-1).reshape(-1, 4)
    return points, faces


def test_refined_layout_keeps_the_short_edges_of_thin_quads_at_round_off_despite_angle_defects():
    points, faces = thin_grid(7, 2000, 0.3)
    rng = np.random.default_rng(3)
    normals = points * np.array([1.0, 0.0, 1.0]) / 0.3
    folded = points + 1e-10 * rng.uniform(-1.0, 1.0, len(points))[:, None] * normals
    assert 1e-12 < np.nanmax(metrics.angle_defects(folded, faces)) < 1e-11  # the round-off of a large exact solve
    flat = lay_out_faces(folded, faces, start=len(faces) // 2)
    edges, _ = topology.edges_from_faces(faces)
    diagonals = np.concatenate([faces[:, [0, 2]], faces[:, [1, 3]]])
    assert metrics.edge_length_drift(folded, flat, edges).max() > 1e-9
    refined = refine_layout(folded, faces, flat)
    assert metrics.edge_length_drift(folded, refined, edges).max() < 1e-12
    assert metrics.edge_length_drift(folded, refined, diagonals).max() < 1e-12


def test_a_step_that_raises_the_largest_residual_is_kept_when_it_lowers_the_sum_of_squares():
    points, faces = thin_grid(3, 40, 0.3)
    edges, _ = topology.edges_from_faces(faces)
    exact = lay_out_faces(points, faces, start=0)
    flat = exact + 3e-3 * np.random.default_rng(1).standard_normal(exact.shape)  # a quarter of the short edges
    assert metrics.edge_length_drift(points, flat, edges).max() > 0.5
    # its first step raises the largest residual: alone, the layout of least largest residual is the input
    assert np.array_equal(refine_layout(points, faces, flat, 1), flat)
    # the steps after it bring every length to round-off
    assert metrics.edge_length_drift(points, refine_layout(points, faces, flat), edges).max() < 1e-12
