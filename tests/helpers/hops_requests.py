"""Recorded Hops requests for the server tests, from real rhino3dm geometry encoded as the Hops client sends it.

``python tests/helpers/hops_requests.py`` rewrites ``data/hops/<endpoint>.json``.

The geometry is the reference case: the hyperbolic paraboloid saddle
(size 1, height 0.1) as a one-face Brep and 7 parallel wavy creases
(amplitude 0.02) flowed onto it, each a degree-3 NURBS curve through 33
points of the flowed curve.  Items are ``{"type": <.NET type>, "data": <JSON
text>}`` as in the Hops client's Resthopper schema; geometry data is
``json.dumps(geometry.Encode())``.  The unfold and validate requests carry
the meshes the develop and unfold endpoints answered, as a Grasshopper
definition chaining Hops components passes them on.
"""

import json
from pathlib import Path

import numpy as np
import rhino3dm

from compas_curvefold.geometry import nurbs
from compas_curvefold.geometry.pattern import flow_along_surface
from compas_curvefold.geometry.pattern import parallel_waves
from compas_curvefold.geometry.surfaces import HyparSurface
from compas_curvefold.io.rhino.convert import curve_to_rhino
from compas_curvefold.io.rhino.convert import surface_to_rhino

HOPS_DATA = Path(__file__).resolve().parents[2] / "data" / "hops"
DIVISIONS, ITERATIONS, MAX_ITERATIONS = 12, 100, 300
ENDPOINTS = ("develop", "unfold", "validate", "pipeline")


def item(type_name, data):
    """One data-tree item."""
    return {"type": type_name, "data": data}


def geometry_item(geometry):
    """A rhino3dm object as a Hops item."""
    return item(f"Rhino.Geometry.{type(geometry).__name__}", json.dumps(geometry.Encode()))


def tree(name, items, path="{0}"):
    """An input with its items on one branch."""
    return {"ParamName": name, "InnerTree": {path: items}}


def request(pointer, values):
    """A /solve body with the fields the Hops client sends."""
    return {
        "absolutetolerance": 0.001,
        "angletolerance": 1.0,
        "modelunits": "Meters",
        "dataversion": 7,
        "algo": None,
        "pointer": pointer,
        "cachesolve": False,
        "values": values,
        "warnings": [],
        "errors": [],
    }


def reference_geometry():
    """The reference case as rhino3dm geometry: (Brep surface, list of NurbsCurve creases)."""
    surface = HyparSurface(size=1.0, height=0.1)
    brep = rhino3dm.Brep.CreateFromSurface(surface_to_rhino(surface.to_nurbs(), rhino3dm))
    curves = []
    for crease in flow_along_surface(parallel_waves(count=7, amplitude=0.02), surface):
        points = crease.at_lengths(np.linspace(0.0, crease.length, 33))
        curves.append(curve_to_rhino(nurbs.interpolate_curve(points, degree=3), rhino3dm))
    return brep, curves


def solve_inputs():
    """The inputs shared by the develop and pipeline requests."""
    brep, curves = reference_geometry()
    return [
        tree("Creases", [geometry_item(c) for c in curves]),
        tree("Divisions", [item("System.Int32", str(DIVISIONS))]),
        tree("Mode", [item("System.String", json.dumps("kangaroo"))]),
        tree("Iterations", [item("System.Int32", str(ITERATIONS))]),
        tree("Surface", [geometry_item(brep)]),
    ]


def output_items(answer, name):
    """The items of one output of a Hops answer."""
    for value in answer["values"]:
        if value["ParamName"] == name:
            return value["InnerTree"]["0"]
    raise KeyError(name)


def build_requests(app):
    """Every endpoint's request, solving develop and unfold with ``app`` (a HopsApp) for the meshes they pass on."""
    inputs = solve_inputs()
    max_iterations = tree("MaxIterations", [item("System.Int32", str(MAX_ITERATIONS))])
    develop = request("curvefold/develop", inputs)
    pipeline = request("curvefold/pipeline", inputs[:4] + [max_iterations, inputs[4]])
    _, developed = app.handle("POST", "/solve", json.dumps(develop).encode())
    folded = tree("Folded", output_items(developed, "Folded"))
    unfold = request("curvefold/unfold", [folded, inputs[2], max_iterations])
    _, unfolded = app.handle("POST", "/solve", json.dumps(unfold).encode())
    flat = tree("Flat", output_items(unfolded, "Flat"))
    validate = request("curvefold/validate", [folded, flat, inputs[0], inputs[2]])
    return {"develop": develop, "unfold": unfold, "validate": validate, "pipeline": pipeline}


def main():
    from compas_curvefold.grasshopper.hops.server import create_app

    HOPS_DATA.mkdir(parents=True, exist_ok=True)
    for name, body in build_requests(create_app()).items():
        (HOPS_DATA / f"{name}.json").write_text(json.dumps(body, indent=1) + "\n")
        print(f"wrote {HOPS_DATA / name}.json")


if __name__ == "__main__":
    main()
