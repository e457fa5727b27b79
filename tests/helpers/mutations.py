"""Mutated copies of real .3dm and FOLD files, for the bad-input and fuzz tests."""

import json

import rhino3dm


def transformed_3dm(source, target, scale=1.0, offset=(0.0, 0.0, 0.0)):
    """Write ``source`` (.3dm) to ``target`` with every object scaled about the origin, then moved.

    Parameters
    ----------
    source, target : str or os.PathLike
    scale : float
        Factor applied to every coordinate.
    offset : (3,) float
        Translation after scaling, model units.
    """
    model = rhino3dm.File3dm.Read(str(source))
    size = rhino3dm.Transform.Scale(rhino3dm.Point3d(0, 0, 0), scale)
    move = rhino3dm.Transform.Translation(rhino3dm.Vector3d(*offset))
    for obj in model.Objects:
        obj.Geometry.Transform(size)
        obj.Geometry.Transform(move)
    model.Write(str(target), 8)
    return target


def edited_fold(source, target, edit):
    """Write the FOLD file ``source`` to ``target`` after ``edit(document)`` changed its JSON in place."""
    with open(source, encoding="utf-8") as stream:
        document = json.load(stream)
    edit(document)
    with open(target, "w", encoding="utf-8") as stream:
        json.dump(document, stream)
    return target
