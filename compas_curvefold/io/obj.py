"""``folded.obj``: the folded quad mesh for other tools (Blender, MeshLab, ...), written by COMPAS's OBJ writer.

One ``v`` line per folded vertex (model units, in vertex order, 12 decimals)
and one ``f`` line per quad, counter-clockwise as in the flat pattern.
"""

from compas.datastructures import Mesh

PRECISION = 12
"""Decimals of the coordinates COMPAS writes (a picometre in metres)."""


def write_obj(path, result):
    """Write the folded mesh of ``result`` as a Wavefront OBJ file.

    Parameters
    ----------
    path : str or os.PathLike
    result : FoldResult

    Returns
    -------
    dict
        ``vertices`` and ``faces`` written.
    """
    mesh = Mesh.from_vertices_and_faces(result.folded.tolist(), result.faces.tolist())
    mesh.to_obj(str(path), precision=PRECISION)
    return {"vertices": mesh.number_of_vertices(), "faces": mesh.number_of_faces()}
