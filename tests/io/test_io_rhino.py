"""Reading and writing input models as .3dm files, with rhino3dm as the reader and writer."""

import re
import struct
import tempfile
from collections import Counter
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest
import rhino3dm
from hypothesis import given
from hypothesis import settings
from hypothesis import strategies as st

from compas_curvefold.errors import InputError
from compas_curvefold.geometry.nurbs import NurbsCurveData
from compas_curvefold.geometry.nurbs import NurbsSurfaceData
from compas_curvefold.io.rhino.convert import curve_to_rhino
from compas_curvefold.io.rhino.convert import surface_to_rhino
from compas_curvefold.io.rhino.read import describe_model
from compas_curvefold.io.rhino.read import read_model
from compas_curvefold.io.rhino.write import write_model

STUFF = Path(__file__).resolve().parents[1] / "data" / "rhino8" / "file3dm_stuff.3dm"
P = rhino3dm.Point3d


# --------------------------------------------------------------------------
# Building blocks
# --------------------------------------------------------------------------


def saddle(weight=1.5):
    """Rational degree (3, 2) patch with 5 x 4 control points over [0, 2] x [0, 1], non-uniform knots."""
    u = np.array([0.0, 0.4, 1.0, 1.5, 2.0])
    v = np.array([0.0, 0.3, 0.7, 1.0])
    x, y = np.meshgrid(u, v, indexing="ij")
    points = np.stack([x, y, 0.5 * (x - 1.0) * (y - 0.5)], axis=-1)
    weights = np.ones((5, 4))
    weights[2, 1] = weight
    weights[1, 2] = 0.75
    return NurbsSurfaceData(3, 2, points, weights, np.array([0, 0, 0, 0.8, 2, 2, 2.0]), np.array([0, 0, 0.4, 1, 1.0]))


def crease(v, degree=3, weight=1.0, count=5):
    """Curve across the saddle at height v: clamped, uniform knots, one weight set to ``weight``."""
    x = np.linspace(0.0, 2.0, count)
    points = np.stack([x, np.full(count, v) + 0.05 * np.sin(3 * x), 0.5 * (x - 1.0) * (v - 0.5)], axis=1)
    weights = np.ones(count)
    weights[count // 2] = weight
    inner = np.linspace(0.0, 1.0, count - degree + 1)
    knots = np.concatenate([np.zeros(degree - 1), inner, np.ones(degree - 1)])
    return NurbsCurveData(degree, points, weights, knots)


def model_with(objects, layers=(), units=rhino3dm.UnitSystem.Meters):
    """A File3dm holding ``objects``: (geometry, layer name or None, object name) triples."""
    model = rhino3dm.File3dm()
    model.Settings.ModelUnitSystem = units
    index = {name: model.Layers.AddLayer(name, (0, 0, 0, 255)) for name in layers}
    for geometry, layer, name in objects:
        attributes = rhino3dm.ObjectAttributes()
        if layer is not None:
            attributes.LayerIndex = index[layer]
        attributes.Name = name
        model.Objects.Add(geometry, attributes)
    return model


def saved(model, path):
    assert model.Write(str(path), 8)
    return path


def junk():
    """A Point and a one-triangle Mesh."""
    mesh = rhino3dm.Mesh()
    for x, y in ((0, 0), (1, 0), (0, 1)):
        mesh.Vertices.Add(x, y, 0)
    mesh.Faces.AddFace(0, 1, 2)
    return [rhino3dm.Point(P(1, 2, 3)), mesh]


@contextmanager
def untouched(path):
    """Assert that the file's bytes and modification time are the same after the block."""
    before = (path.read_bytes(), path.stat().st_mtime_ns)
    yield
    assert (path.read_bytes(), path.stat().st_mtime_ns) == before


def fails(path, *words, **layers):
    """read_model(path) raises InputError whose one-line message holds ``words``; the file is unchanged."""
    with untouched(path), pytest.raises(InputError) as caught:
        read_model(path, **layers)
    message = str(caught.value)
    assert "\n" not in message and ";" in message
    for word in words:
        assert word in message
    return message


def assert_same_surface(a, b):
    assert (a.degree_u, a.degree_v) == (b.degree_u, b.degree_v)
    for name in ("control_points", "weights", "knots_u", "knots_v"):
        np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=0, atol=1e-12)


def assert_same_curve(a, b):
    assert a.degree == b.degree
    for name in ("control_points", "weights", "knots"):
        np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=0, atol=1e-12)


def xyz(point):
    """[X, Y, Z] of a rhino3dm Point3d or Vector3d."""
    return [point.X, point.Y, point.Z]


def object_lines(listing):
    return [line.strip() for line in listing.splitlines() if re.match(r"\s+#\d+ ", line)]


# --------------------------------------------------------------------------
# Round trip
# --------------------------------------------------------------------------


@pytest.mark.parametrize("as_brep", [False, True])
def test_round_trip_keeps_nurbs_data_units_and_names(tmp_path, as_brep):
    surface = saddle()
    curves = [crease(0.2, degree=3, weight=0.6), crease(0.5, degree=2, count=4), crease(0.8, degree=1, count=3)]
    path = tmp_path / "model.3dm"
    write_model(path, surface, curves, units="Millimeters", curve_names=["a", "b", "c"], as_brep=as_brep)

    model = read_model(path)

    assert_same_surface(model.surface, surface)
    assert len(model.curves) == 3
    for read, written in zip(model.curves, curves):
        assert_same_curve(read, written)
    assert model.curve_names == ["a", "b", "c"]
    assert (model.units, model.unit_scale) == ("Millimeters", 0.001)
    assert model.path == str(path)
    kind = "Brep" if as_brep else "NurbsSurface"
    assert any(line.startswith("#0 " + kind) and ": surface" in line for line in model.found)
    assert rhino3dm.File3dm.Read(str(path)).Settings.ModelUnitSystem == rhino3dm.UnitSystem.Millimeters


@settings(max_examples=25, deadline=None)
@given(
    degree_u=st.integers(1, 3),
    degree_v=st.integers(1, 3),
    extra=st.tuples(st.integers(0, 3), st.integers(0, 3)),
    seed=st.integers(0, 2**32 - 1),
    as_brep=st.booleans(),
)
def test_round_trip_of_random_rational_nets_is_exact(degree_u, degree_v, extra, seed, as_brep):
    rng = np.random.default_rng(seed)
    nu, nv = degree_u + 1 + extra[0], degree_v + 1 + extra[1]
    grid = np.stack(np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij"), axis=-1).astype(float)
    points = np.concatenate([grid, rng.normal(size=(nu, nv, 1))], axis=-1) + rng.normal(scale=0.1, size=(nu, nv, 3))
    knots_u = np.sort(np.concatenate([np.zeros(degree_u), rng.uniform(0.1, 0.9, nu - degree_u - 1), np.ones(degree_u)]))
    knots_v = np.sort(np.concatenate([np.zeros(degree_v), rng.uniform(0.1, 0.9, nv - degree_v - 1), np.ones(degree_v)]))
    surface = NurbsSurfaceData(degree_u, degree_v, points, rng.uniform(0.5, 2.0, (nu, nv)), knots_u, knots_v)
    curves = [crease(0.1 + 0.3 * k, degree=1 + k, weight=rng.uniform(0.5, 2.0), count=4 + k) for k in range(3)]
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "random.3dm"
        write_model(path, surface, curves, as_brep=as_brep)
        model = read_model(path)
    assert_same_surface(model.surface, surface)
    for read, written in zip(model.curves, curves):
        assert_same_curve(read, written)


def test_surface_and_creases_may_share_one_layer(tmp_path):
    path = tmp_path / "shared.3dm"
    write_model(path, saddle(), [crease(0.2), crease(0.8)], surface_layer="input", crease_layer="input")
    assert [layer.Name for layer in rhino3dm.File3dm.Read(str(path)).Layers] == ["input"]

    model = read_model(path, surface_layer="input", crease_layer="input")

    assert_same_surface(model.surface, saddle())
    assert len(model.curves) == 2


def test_write_model_rejects_unknown_units_and_wrong_name_count(tmp_path):
    with pytest.raises(ValueError, match="unknown units"):
        write_model(tmp_path / "a.3dm", saddle(), [crease(0.2), crease(0.8)], units="cubits")
    with pytest.raises(ValueError, match="one name per curve"):
        write_model(tmp_path / "b.3dm", saddle(), [crease(0.2), crease(0.8)], curve_names=["only one"])
    assert not list(tmp_path.iterdir())


# --------------------------------------------------------------------------
# Curve classes, layers and what is skipped
# --------------------------------------------------------------------------


def five_curve_classes():
    """(class name, rhino3dm curve) pairs: LineCurve, PolylineCurve, ArcCurve, NurbsCurve, PolyCurve."""
    poly = rhino3dm.PolyCurve()
    assert poly.Append(rhino3dm.Line(P(0, 0.9, 0), P(1, 0.9, 0)))
    assert poly.Append(rhino3dm.Arc(P(1, 0.9, 0), P(1.5, 1.0, 0), P(2, 0.9, 0)))
    return [
        ("LineCurve", rhino3dm.LineCurve(P(0, 0.1, 0), P(2, 0.1, 0))),
        ("PolylineCurve", rhino3dm.PolylineCurve(rhino3dm.Point3dList([P(0, 0.3, 0), P(1, 0.35, 0), P(2, 0.3, 0)]))),
        ("ArcCurve", rhino3dm.ArcCurve.CreateFromArc(rhino3dm.Arc(P(0, 0.5, 0), P(1, 0.6, 0), P(2, 0.5, 0)))),
        (
            "NurbsCurve",
            rhino3dm.NurbsCurve.Create(False, 3, [P(0, 0.7, 0), P(0.7, 0.8, 0), P(1.3, 0.6, 0), P(2, 0.7, 0)]),
        ),
        ("PolyCurve", poly),
    ]


def test_curves_of_every_class_are_read_and_junk_is_skipped(tmp_path):
    classes = five_curve_classes()
    objects = [(surface_to_rhino(saddle(), rhino3dm), "surface", "")]
    objects += [(curve, "creases", "") for _, curve in classes]
    objects += [(thing, "junk", "") for thing in junk()]
    path = saved(model_with(objects, layers=("surface", "creases", "junk")), tmp_path / "classes.3dm")

    model = read_model(path)

    assert model.curve_names == [f"{name} #{k}" for k, (name, _) in enumerate(classes, start=1)]
    for data, (_, curve) in zip(model.curves, classes):
        np.testing.assert_allclose(data.control_points[0], xyz(curve.PointAtStart), atol=1e-12)
        np.testing.assert_allclose(data.control_points[-1], xyz(curve.PointAtEnd), atol=1e-12)
    arc_weights = model.curves[2].weights
    assert arc_weights.min() < 1.0  # the arc is read as a rational curve
    assert len(model.found) == 1 + len(classes) + 2
    assert re.match(r"#6 Point on layer 'junk': skipped \(.+\)", model.found[6])
    assert re.match(r"#7 Mesh on layer 'junk': skipped \(.+\)", model.found[7])
    assert all(": crease '" in line for line in model.found[1:6])


def test_describe_model_lists_every_object_and_the_outcome(tmp_path):
    objects = [(surface_to_rhino(saddle(), rhino3dm), "surface", "")]
    objects += [(curve_to_rhino(crease(v), rhino3dm), "creases", f"c{v}") for v in (0.2, 0.8)]
    objects += [(thing, "junk", "") for thing in junk()]
    path = saved(model_with(objects, layers=("surface", "creases", "junk")), tmp_path / "listing.3dm")

    with untouched(path):
        listing = describe_model(path)

    lines = object_lines(listing)
    assert [line.split()[1] for line in lines] == ["NurbsSurface", "NurbsCurve", "NurbsCurve", "Point", "Mesh"]
    assert "crease 'c0.2'" in lines[1] and "crease 'c0.8'" in lines[2]
    assert listing.splitlines()[-1] == "reads as: surface #0 NurbsSurface and 2 creases"
    assert read_model(path).found == lines


def test_without_layers_the_only_surface_and_every_curve_are_read(tmp_path):
    objects = [(curve_to_rhino(crease(0.2), rhino3dm), "misc", "")]
    objects += [(rhino3dm.Brep.CreateFromSurface(surface_to_rhino(saddle(), rhino3dm)), None, "")]
    objects += [(curve_to_rhino(crease(v), rhino3dm), "other", "") for v in (0.5, 0.8)]
    objects += [(thing, "other", "") for thing in junk()]
    path = saved(model_with(objects, layers=("misc", "other")), tmp_path / "nolayers.3dm")

    model = read_model(path)

    assert_same_surface(model.surface, saddle())
    assert model.curve_names == ["NurbsCurve #0", "NurbsCurve #2", "NurbsCurve #3"]
    for data, v in zip(model.curves, (0.2, 0.5, 0.8)):
        assert_same_curve(data, crease(v))
    assert "absent, so the only surface in the file is used" in describe_model(path)


def test_layers_match_case_insensitively_on_name_or_full_path(tmp_path):
    model = rhino3dm.File3dm()
    parent = rhino3dm.Layer()
    parent.Name = "Input"
    model.Layers.Add(parent)
    parent_id = model.Layers.FindIndex(0).Id
    for name in ("Target", "Folds"):
        layer = rhino3dm.Layer()
        layer.Name = name
        layer.ParentLayerId = parent_id
        model.Layers.Add(layer)
    off = model.Layers.AddLayer("elsewhere", (0, 0, 0, 255))
    for geometry, layer_index in [
        (surface_to_rhino(saddle(), rhino3dm), 1),
        (surface_to_rhino(saddle(weight=2.0), rhino3dm), off),
        (curve_to_rhino(crease(0.2), rhino3dm), 2),
        (curve_to_rhino(crease(0.5), rhino3dm), off),
        (curve_to_rhino(crease(0.8), rhino3dm), 2),
    ]:
        attributes = rhino3dm.ObjectAttributes()
        attributes.LayerIndex = layer_index
        model.Objects.Add(geometry, attributes)
    path = saved(model, tmp_path / "nested.3dm")
    assert [layer.FullPath for layer in rhino3dm.File3dm.Read(str(path)).Layers][1:3] == [
        "Input::Target",
        "Input::Folds",
    ]

    by_name = read_model(path, surface_layer="TARGET", crease_layer="folds")
    by_path = read_model(path, surface_layer="input::target", crease_layer="INPUT::Folds")

    for model_input in (by_name, by_path):
        assert_same_surface(model_input.surface, saddle())
        assert model_input.curve_names == ["NurbsCurve #2", "NurbsCurve #4"]
        assert "skipped (not on layer" in model_input.found[1] and "skipped (not on layer" in model_input.found[3]


def test_flipped_brep_face_is_read_with_rhinos_normal(tmp_path):
    brep = rhino3dm.Brep.CreateFromSurface(surface_to_rhino(saddle(), rhino3dm))
    brep.Flip()
    path = saved(
        model_with(
            [(brep, "surface", "")] + [(curve_to_rhino(crease(v), rhino3dm), "creases", "") for v in (0.2, 0.8)],
            layers=("surface", "creases"),
        ),
        tmp_path / "flipped.3dm",
    )
    assert rhino3dm.File3dm.Read(str(path)).Objects[0].Geometry.Faces[0].OrientationIsReversed

    model = read_model(path)

    read, original = surface_to_rhino(model.surface, rhino3dm), surface_to_rhino(saddle(), rhino3dm)
    for u, v in [(0.1, 0.2), (0.9, 0.5), (1.7, 0.9)]:
        np.testing.assert_allclose(xyz(read.PointAt(2.0 - u, v)), xyz(original.PointAt(u, v)), atol=1e-12)
        np.testing.assert_allclose(xyz(read.NormalAt(2.0 - u, v)), -np.array(xyz(original.NormalAt(u, v))), atol=1e-12)
    assert "face flipped" in model.found[0]


# --------------------------------------------------------------------------
# The real Rhino 8 file
# --------------------------------------------------------------------------


def stuff_objects():
    return list(rhino3dm.File3dm.Read(str(STUFF)).Objects)


def test_real_rhino8_file_is_listed_object_by_object():
    objects = stuff_objects()
    with untouched(STUFF):
        listing = describe_model(STUFF)
    lines = object_lines(listing)

    assert Counter(re.match(r"#\d+ (\w+) on layer", line).group(1) for line in lines) == Counter(
        type(obj.Geometry).__name__ for obj in objects
    )
    assert [int(line.split()[0][1:]) for line in lines] == list(range(len(objects)))
    by_class = {}
    for line in lines:
        by_class.setdefault(line.split()[1], set()).add(line.split(": ", 1)[1].split(" ")[0])
    for kind in ("Extrusion", "Point", "PointCloud", "InstanceReference"):
        assert by_class[kind] == {"skipped"}
    for kind in ("PolylineCurve", "ArcCurve", "NurbsCurve"):
        assert by_class[kind] == {"crease"}
    block_geometry = sum(obj.Attributes.IsInstanceDefinitionObject for obj in objects)
    assert sum("block definition 'Block 01'" in line for line in lines) == block_geometry == 3
    assert any("Brep with 5 faces" in line for line in lines)
    assert "units Millimeters" in listing
    assert listing.splitlines()[-1].startswith("problem: ")


def test_real_rhino8_file_has_several_surfaces_and_no_surface_layer():
    candidates = [
        obj
        for obj in stuff_objects()
        if isinstance(obj.Geometry, rhino3dm.Brep)
        and len(obj.Geometry.Faces) == 1
        and not obj.Attributes.IsInstanceDefinitionObject
    ]
    fails(
        STUFF,
        f"{len(candidates)} surfaces",
        "no layer named 'surface'",
        "put the target surface on a layer named 'surface'",
    )


def test_real_rhino8_file_reads_when_the_breps_layer_is_the_surface_layer():
    objects = stuff_objects()
    layers = {layer.Index: layer.Name for layer in rhino3dm.File3dm.Read(str(STUFF)).Layers}
    (brep,) = [
        obj.Geometry
        for obj in objects
        if layers[obj.Attributes.LayerIndex] == "Breps"
        and isinstance(obj.Geometry, rhino3dm.Brep)
        and len(obj.Geometry.Faces) == 1
        and not obj.Attributes.IsInstanceDefinitionObject
    ]
    curves = [obj.Geometry for obj in objects if isinstance(obj.Geometry, rhino3dm.Curve)]

    with untouched(STUFF):
        model = read_model(STUFF, surface_layer="breps")

    box = brep.GetBoundingBox()
    corners = model.surface.control_points.reshape(-1, 3)
    np.testing.assert_allclose(corners.min(axis=0), xyz(box.Min), atol=1e-9)
    np.testing.assert_allclose(corners.max(axis=0), xyz(box.Max), atol=1e-9)
    assert [name.split(" #")[0] for name in model.curve_names] == [type(c).__name__ for c in curves]
    for data, curve in zip(model.curves, curves):
        np.testing.assert_allclose(data.control_points[0], xyz(curve.PointAtStart), atol=1e-9)
        np.testing.assert_allclose(data.control_points[-1], xyz(curve.PointAtEnd), atol=1e-9)
    assert (model.units, model.unit_scale) == ("Millimeters", 0.001)


def test_real_rhino8_file_without_curves_on_the_chosen_crease_layer():
    fails(STUFF, "found 0 crease curves on layer 'Points'", surface_layer="Breps", crease_layer="Points")


# --------------------------------------------------------------------------
# Errors
# --------------------------------------------------------------------------


def test_missing_file(tmp_path):
    path = tmp_path / "nowhere.3dm"
    with pytest.raises(InputError, match="not found.*nowhere.3dm; check the path"):
        read_model(path)
    assert not path.exists()


def test_folder_instead_of_file(tmp_path):
    with pytest.raises(InputError, match="is a folder, not a .3dm file"):
        read_model(tmp_path)


@pytest.mark.parametrize(
    "content",
    [b"", b"solid cube\nendsolid\n", b"\x89PNG\r\n\x1a\n" + bytes(64), b"3D Geometry File Form"],
    ids=["empty", "stl", "png", "short-header"],
)
def test_not_a_3dm_file(tmp_path, content):
    path = tmp_path / "fake.3dm"
    path.write_bytes(content)
    fails(path, "is not a Rhino .3dm file", "3D Geometry File Format")


def test_header_without_version(tmp_path):
    path = tmp_path / "header.3dm"
    path.write_bytes(b"3D Geometry File Format " + b"version!" + bytes(64))
    fails(path, "damaged .3dm header")


@pytest.mark.parametrize("keep", [0.5, "no end mark", "one byte short", "header only"])
def test_truncated_file(tmp_path, keep):
    data = STUFF.read_bytes()
    size = {0.5: len(data) // 2, "no end mark": len(data) - 20, "one byte short": len(data) - 1, "header only": 32}[
        keep
    ]
    path = tmp_path / "cut.3dm"
    path.write_bytes(data[:size])
    fails(path, "truncated")


def test_truncated_written_model(tmp_path):
    whole = tmp_path / "whole.3dm"
    write_model(whole, saddle(), [crease(0.2), crease(0.8)])
    data = whole.read_bytes()
    path = tmp_path / "half.3dm"
    path.write_bytes(data[: len(data) // 2])
    fails(path, "truncated")


def test_damaged_object_record_with_intact_end_mark(tmp_path):
    """Zeroing one object record in the middle makes rhino3dm stop reading there, silently."""
    model = rhino3dm.File3dm()
    for k in range(20):
        model.Objects.AddLine(P(0, k, 0), P(1, k, 0))
    data = bytearray(saved(model, tmp_path / "lines.3dm").read_bytes())
    object_record = struct.pack("<I", 0x20008070)  # TCODE_OBJECT_RECORD, then an 8-byte length
    starts = [match.start() for match in re.finditer(re.escape(object_record), bytes(data))]
    assert len(starts) == 20
    body = starts[10] + 12
    data[body : body + 16] = bytes(16)
    path = tmp_path / "damaged.3dm"
    path.write_bytes(bytes(data))
    read = rhino3dm.File3dm.Read(str(path))
    assert read is None or len(read.Objects) < 20

    fails(path, "damaged")


def test_no_surface(tmp_path):
    objects = [(curve_to_rhino(crease(v), rhino3dm), None, "") for v in (0.2, 0.8)] + [(junk()[1], None, "")]
    path = saved(model_with(objects), tmp_path / "nosurface.3dm")
    fails(path, "no surface in the file", "layer named 'surface'")


def test_no_surface_on_the_surface_layer(tmp_path):
    objects = [(junk()[1], "surface", ""), (surface_to_rhino(saddle(), rhino3dm), "other", "")]
    objects += [(curve_to_rhino(crease(v), rhino3dm), "creases", "") for v in (0.2, 0.8)]
    path = saved(model_with(objects, layers=("surface", "other", "creases")), tmp_path / "emptylayer.3dm")
    fails(path, "no surface on layer 'surface'", "Mesh", "put the target surface on it")


def test_several_surfaces_and_no_surface_layer(tmp_path):
    objects = [(surface_to_rhino(saddle(w), rhino3dm), None, "") for w in (1.0, 2.0, 3.0)]
    objects += [(curve_to_rhino(crease(v), rhino3dm), None, "") for v in (0.2, 0.8)]
    path = saved(model_with(objects), tmp_path / "three.3dm")
    fails(path, "3 surfaces in the file", "put the target surface on a layer named 'surface'")


def test_several_surfaces_on_the_surface_layer(tmp_path):
    objects = [(surface_to_rhino(saddle(w), rhino3dm), "surface", "") for w in (1.0, 2.0)]
    objects += [(curve_to_rhino(crease(v), rhino3dm), "creases", "") for v in (0.2, 0.8)]
    path = saved(model_with(objects, layers=("surface", "creases")), tmp_path / "two.3dm")
    fails(path, "layer 'surface' holds 2 surfaces", "keep only the target surface")


@pytest.mark.parametrize("count", [0, 1])
def test_fewer_than_two_creases(tmp_path, count):
    objects = [(surface_to_rhino(saddle(), rhino3dm), None, "")] + [
        (curve_to_rhino(crease(0.5), rhino3dm), None, "")
    ] * count
    path = saved(model_with(objects), tmp_path / "few.3dm")
    fails(path, f"found {count} crease curve", "in the file", "draw at least two crease curves")


def test_zero_length_crease(tmp_path):
    point = np.array([[1.0, 0.5, 0.0]] * 4)
    dot = NurbsCurveData(3, point, np.ones(4), np.array([0, 0, 0, 1, 1, 1.0]))
    path = tmp_path / "dot.3dm"
    write_model(path, saddle(), [crease(0.2), dot, crease(0.8)], curve_names=["a", "dot", "b"])
    fails(path, "crease 'dot' has zero length", "all its control points coincide", "delete or redraw it")


def test_zero_length_line_curve(tmp_path):
    objects = [(surface_to_rhino(saddle(), rhino3dm), None, "")]
    objects += [
        (rhino3dm.LineCurve(P(1, 1, 0), P(1, 1, 0)), None, ""),
        (curve_to_rhino(crease(0.2), rhino3dm), None, ""),
    ]
    objects += [(curve_to_rhino(crease(0.8), rhino3dm), None, "")]
    path = saved(model_with(objects), tmp_path / "zeroline.3dm")
    fails(path, "crease 'LineCurve #1' has zero length")


def test_tiny_crease_relative_to_the_model(tmp_path):
    tiny = NurbsCurveData(1, np.array([[1.0, 0.5, 0.0], [1.0 + 1e-9, 0.5, 0.0]]), np.ones(2), np.array([0.0, 1.0]))
    path = tmp_path / "tiny.3dm"
    write_model(path, saddle(), [crease(0.2), tiny, crease(0.8)], units="Millimeters", curve_names=["a", "tiny", "b"])
    message = fails(path, "crease 'tiny' is degenerate", "Millimeters", "delete or redraw it")
    assert "1e-09 Millimeters long" in message


def test_short_crease_is_not_degenerate(tmp_path):
    short = NurbsCurveData(1, np.array([[1.0, 0.5, 0.0], [1.001, 0.5, 0.0]]), np.ones(2), np.array([0.0, 1.0]))
    path = tmp_path / "short.3dm"
    write_model(path, saddle(), [crease(0.2), short, crease(0.8)])
    assert len(read_model(path).curves) == 3
