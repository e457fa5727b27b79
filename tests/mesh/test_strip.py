"""Strip mesh topology: counts, kinds, orientation, and the COMPAS mesh at the edge."""

import numpy as np
import pytest

from compas_curvefold.errors import InputError
from compas_curvefold.geometry.curves import CreaseCurve
from compas_curvefold.mesh.strip import strip_mesh
from compas_curvefold.mesh.strip import strip_topology


@pytest.mark.parametrize("curves, divisions, closed", [(3, 4, False), (5, 7, False), (4, 6, True)])
def test_counts_and_kinds(curves, divisions, closed):
    faces, edges, edge_faces, kind, curve, npc = strip_topology(curves, divisions, closed)
    assert npc == (divisions if closed else divisions + 1)
    assert len(faces) == (curves - 1) * divisions
    along = divisions * curves
    across = npc * (curves - 1)
    assert len(edges) == along + across
    assert np.count_nonzero(kind == "crease") == divisions * (curves - 2)
    end_rulings = 0 if closed else 2 * (curves - 1)
    assert np.count_nonzero(kind == "boundary") == 2 * divisions + end_rulings
    assert np.all((curve >= 0) == (edges // npc)[:, 0].__eq__((edges // npc)[:, 1]))
    # boundary edges are exactly the edges with one face
    assert np.array_equal(kind == "boundary", edge_faces[:, 1] < 0)


def test_left_face_traverses_each_edge_forwards():
    faces, edges, edge_faces, *_ = strip_topology(4, 5, True)
    for (a, b), (left, right) in zip(edges, edge_faces):
        f = list(faces[left])
        assert f[(f.index(a) + 1) % 4] == b
        if right >= 0:
            g = list(faces[right])
            assert g[(g.index(b) + 1) % 4] == a


def test_strip_mesh_rows_follow_the_curves_and_convert_to_compas():
    x = np.linspace(0, 1, 100)
    curves = [CreaseCurve(np.column_stack([x, 0 * x + y, 0 * x])) for y in (0.0, 0.5, 1.0)]
    mesh = strip_mesh(curves, 8)
    assert mesh.vertices[mesh.rows[1]][:, 1] == pytest.approx(0.5)
    assert mesh.vertices[mesh.rows[2, -1]] == pytest.approx([1.0, 1.0, 0.0])
    cmesh = mesh.to_compas()
    assert cmesh.number_of_faces() == 16
    assert cmesh.number_of_edges() == len(mesh.edges)
    kinds = {cmesh.edge_attribute(tuple(e), "kind") for e in mesh.edges.tolist()}
    assert kinds == {"boundary", "crease", "ruling"}


def test_too_few_divisions_is_bad_input():
    x = np.linspace(0, 1, 10)
    curves = [CreaseCurve(np.column_stack([x, 0 * x + y, 0 * x])) for y in (0.0, 1.0)]
    with pytest.raises(InputError, match="at least 2"):
        strip_mesh(curves, 1)
