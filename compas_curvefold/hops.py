"""The Hops server: the pipeline's stages as Hops components for Grasshopper (Rhino 7 and 8) and Rhino.Compute.

Endpoints, each a Hops component (paste ``http://<host>:<port>/curvefold/<name>``
into a Hops component's Path):

* ``/curvefold/develop``: Creases, Divisions, Mode, Iterations, Surface ->
  Folded, Rulings, AngleSums, Report;
* ``/curvefold/unfold``: Folded, Mode, MaxIterations -> Flat, Mountain,
  Valley, Boundary, Report;
* ``/curvefold/validate``: Folded, Flat, Creases, Mode -> Report, Deviation, Passed;
* ``/curvefold/pipeline``: Creases, Divisions, Mode, Iterations,
  MaxIterations, Surface -> Folded, Flat, Mountain, Valley, Report.

The protocol is the one the Hops client speaks (ghhops-server 1.5.5 is the
reference): ``GET /`` lists every component's metadata, ``GET <uri>`` gives
one, ``POST /solve`` runs the component named by the body's ``pointer`` on
its ``values`` -- a list of ``{"ParamName", "InnerTree": {path: [{"type",
"data"}]}}`` whose ``data`` is JSON text (geometry as ``CommonObject.Encode()``
JSON).  The answer is ``{"values": [...], "errors": [], "warnings": [...]}``
with every output on branch ``0``.

The metadata comes from ghhops-server's parameter classes, so a Hops client
sees exactly what it expects; the solve is handled here, without the
limitations of ghhops-server 1.5.5: inputs on any branch (``{0;0}`` after a
graft), omitted optional inputs take their defaults, a malformed or
incomplete request gets HTTP 400 with a JSON error naming the problem (404
for an unknown component, 500 for a failure of the server itself) and the
server keeps serving; requests are served concurrently, one thread each;
nothing is printed per request and the root logger is left alone.
Geometry is rhino3dm's, so meshes come back with float32 vertices.
"""

import json
import logging
import math
from dataclasses import dataclass
from http.server import BaseHTTPRequestHandler
from http.server import ThreadingHTTPServer
from typing import Any
from typing import Callable
from typing import List
from urllib.parse import urlsplit

import numpy as np
import rhino3dm

from compas_curvefold import conversions as cv
from compas_curvefold.curves import prepare_creases
from compas_curvefold.develop import DevelopSettings
from compas_curvefold.errors import InputError
from compas_curvefold.metrics import angle_defects
from compas_curvefold.metrics import check_limits
from compas_curvefold.metrics import corner_angle_sums
from compas_curvefold.metrics import face_planarity
from compas_curvefold.metrics import untouched_strip
from compas_curvefold.pipeline import MODES
from compas_curvefold.pipeline import Model
from compas_curvefold.pipeline import fold
from compas_curvefold.unfold import UnfoldSettings

LOG = logging.getLogger(__name__)

MAX_BODY = 64 * 2**20
"""Largest request body accepted, bytes."""

CATEGORY, SUBCATEGORY = "CurveFold", "Hops"
_GEOMETRY = {"Curve": rhino3dm.Curve, "Surface": (rhino3dm.Surface, rhino3dm.Brep), "Mesh": rhino3dm.Mesh}
_HOPS_CLASS = {
    "Curve": "HopsCurve",
    "Surface": "HopsSurface",
    "Mesh": "HopsMesh",
    "Integer": "HopsInteger",
    "Number": "HopsNumber",
    "Text": "HopsString",
    "Boolean": "HopsBoolean",
}


class HopsError(Exception):
    """A request the server answers with an error: HTTP ``status`` and a one-line message."""

    def __init__(self, status, message):
        super().__init__(message)
        self.status = status


# --------------------------------------------------------------------------- ghhops-server


def ghhops():
    """The ``ghhops_server`` module, imported without the DEBUG root-logger set-up its import performs.

    ghhops-server 1.5.5 calls ``logging.basicConfig(level=DEBUG)`` when it is
    imported; the root logger's handlers and level are put back as they were,
    and its own "Hops" logger is quietened to warnings.

    Raises
    ------
    InputError
        When ghhops-server is not installed.
    """
    root = logging.getLogger()
    handlers, level = list(root.handlers), root.level
    try:
        import ghhops_server
    except ImportError as error:
        raise InputError(
            "the Hops server needs ghhops-server; install it with pip install 'compas_curvefold[hops]'"
        ) from error
    finally:
        root.handlers[:] = handlers
        root.setLevel(level)
    logging.getLogger("Hops").setLevel(logging.WARNING)
    return ghhops_server


# --------------------------------------------------------------------------- components


@dataclass
class Param:
    """A Hops input or output.

    Attributes
    ----------
    kind : str
        "Curve", "Surface", "Mesh", "Integer", "Number", "Text" or "Boolean".
    name, nickname, description : str
    access : str
        "item" or "list".
    optional : bool
        Inputs only: may be omitted (then ``default`` is used).
    default : object
        Inputs only.
    """

    kind: str
    name: str
    nickname: str
    description: str
    access: str = "item"
    optional: bool = False
    default: Any = None

    def hops(self, hs):
        """The ghhops-server parameter object describing this parameter."""
        access = hs.HopsParamAccess.LIST if self.access == "list" else hs.HopsParamAccess.ITEM
        cls = getattr(hs, _HOPS_CLASS[self.kind])
        return cls(self.name, self.nickname, self.description, access, self.optional, self.default)


@dataclass
class Endpoint:
    """A Hops component: ``handler(context, **inputs)`` returns ``(outputs by name, warnings)``."""

    uri: str
    name: str
    nickname: str
    description: str
    inputs: List[Param]
    outputs: List[Param]
    handler: Callable

    def metadata(self, hs):
        """The component's metadata as ghhops-server 1.5.5 writes it (``GET <uri>``).

        ghhops-server has no word for an optional input; here an optional
        input has ``AtLeast`` 0, so the Hops client may leave it unconnected.
        """
        component = hs.component.HopsComponent(
            uri=self.uri,
            name=self.name,
            nickname=self.nickname,
            desc=self.description,
            cat=CATEGORY,
            subcat=SUBCATEGORY,
            icon=None,
            inputs=[p.hops(hs) for p in self.inputs],
            outputs=[p.hops(hs) for p in self.outputs],
            handler=self.handler,
        )
        data = component.encode()
        data["Inputs"] = [p.encode() for p in component.inputs]
        data["Outputs"] = [p.encode() for p in component.outputs]
        for param, encoded in zip(self.inputs, data["Inputs"]):
            if param.optional:
                encoded["AtLeast"] = 0
        return data


_CREASES = Param("Curve", "Creases", "C", "Crease curves on the target surface, any order and orientation.", "list")
_DIVISIONS = Param("Integer", "Divisions", "N", "Segments along every crease.", optional=True, default=32)
_MODE = Param("Text", "Mode", "M", f"Solve mode: {' or '.join(MODES)}.", optional=True, default="kangaroo")
_ITERATIONS = Param(
    "Integer", "Iterations", "I", "Iterations of the developable-strip solve.", optional=True, default=2000
)
_MAX_ITERATIONS = Param(
    "Integer", "MaxIterations", "X", "Most iterations of the unfolding (Zombie) solve.", optional=True, default=20000
)
_SURFACE = Param("Surface", "Surface", "S", "Target surface the creases were drawn on (optional).", optional=True)
_FOLDED_IN = Param("Mesh", "Folded", "F", "Folded strip mesh from /curvefold/develop.")
_FOLDED_OUT = Param("Mesh", "Folded", "F", "Developable folded quad mesh.")
_FLAT = Param("Mesh", "Flat", "P", "Flat pattern: same topology, on World XY.")
_REPORT = Param("Text", "Report", "R", "Figures and settings as JSON text.")
_MOUNTAIN = Param("Curve", "Mountain", "Mo", "Mountain creases of the flat pattern.", "list")
_VALLEY = Param("Curve", "Valley", "Va", "Valley creases of the flat pattern.", "list")


def _folded_input(mesh, context):
    """A Rhino strip mesh as the exchange object of ``conversions``, in the request's units."""
    return cv.strip_to_compas(cv.strip_from_arrays(*cv.mesh_arrays(mesh)), units=context["units"])


def _strip_outputs(mesh):
    strip, attributes = cv.strip_from_compas(mesh)
    return strip, attributes, cv.mesh_to_rhino(strip.vertices, strip.faces, rhino3dm)


def _develop_report(strip, attributes):
    """Developability figures of a folded strip mesh against its untouched strip mesh."""
    untouched = untouched_strip(attributes["design_curves"], strip.n_per_curve, strip.closed)
    planarity = face_planarity(strip.vertices, strip.faces).max()
    baseline = face_planarity(untouched, strip.faces).max()
    defects = angle_defects(strip.vertices, strip.faces)
    stage = attributes["develop"]
    return {
        "mode": attributes["mode"],
        "vertices": len(strip.vertices),
        "faces": len(strip.faces),
        "divisions": attributes["divisions"],
        "iterations": stage["iterations"],
        "seconds": stage["seconds"],
        "planarity_max": planarity,
        "baseline_planarity_max": baseline,
        "planarity_gain": baseline / max(planarity, 1e-300),
        "angle_defect_max": float(np.nanmax(defects)) if np.any(np.isfinite(defects)) else 0.0,
        "settings": stage["settings"],
    }


def _develop_settings(iterations):
    return DevelopSettings(iterations=int(iterations))


def _unfold_settings(max_iterations):
    return UnfoldSettings(max_iterations=int(max_iterations))


def _unconverged(report):
    """The warning of a report whose solve did not converge (none when it did)."""
    if report.get("converged") is not False:
        return []
    if report.get("mode") == "kangaroo":
        return ["the unfolding stopped at MaxIterations before its movement threshold; raise MaxIterations"]
    return [f"the {report.get('mode')} solve did not converge; the Report gives the figures it reached"]


def solve_develop(context, Creases, Divisions, Mode, Iterations, Surface):
    """``/curvefold/develop``: the creases' strip mesh folded developable."""
    surface = cv.target_surface(Surface) if Surface is not None else None
    folded = cv.develop_strips(
        cv.crease_curves(Creases), Divisions, Mode, _develop_settings(Iterations), surface, context["units"]
    )
    strip, attributes, mesh = _strip_outputs(folded)
    rulings = cv.lines_to_rhino(strip.vertices, strip.edges[strip.edge_kind == "ruling"], rhino3dm)
    outputs = {
        "Folded": mesh,
        "Rulings": rulings,
        "AngleSums": corner_angle_sums(strip.vertices, strip.faces).tolist(),
        "Report": cv.json_text(_develop_report(strip, attributes)),
    }
    return outputs, []


def solve_unfold(context, Folded, Mode, MaxIterations):
    """``/curvefold/unfold``: the flat pattern of a folded strip mesh."""
    folded = _folded_input(Folded, context)
    flat = cv.unfold_strips(folded, Mode, _unfold_settings(MaxIterations))
    result = cv.result_from_strips(folded, flat)
    mountain, valley, boundary = cv.pattern_lines(result, rhino3dm)
    _, _, mesh = _strip_outputs(flat)
    outputs = {
        "Flat": mesh,
        "Mountain": mountain,
        "Valley": valley,
        "Boundary": boundary,
        "Report": cv.json_text(result.report),
    }
    return outputs, _unconverged(result.report)


def solve_validate(context, Folded, Flat, Creases, Mode):
    """``/curvefold/validate``: the harness figures of a folded mesh and its flat pattern."""
    from compas_curvefold.io.preview import angle_sum_deviation  # matplotlib, imported when first needed

    design = [c.points for c in prepare_creases(cv.crease_curves(Creases))] if Creases else None
    result = cv.result_from_strips(_folded_input(Folded, context), _folded_input(Flat, context), design)
    report = result.report
    report["mode"] = Mode
    failures = check_limits(report, Mode)
    report.update(passed=not failures, failures=failures)
    outputs = {
        "Report": cv.json_text(report),
        "Deviation": angle_sum_deviation(result).tolist(),
        "Passed": not failures,
    }
    return outputs, [f"limit not met: {line}" for line in failures]


def solve_pipeline(context, Creases, Divisions, Mode, Iterations, MaxIterations, Surface):
    """``/curvefold/pipeline``: the whole run, as ``pipeline.fold``."""
    surface = cv.target_surface(Surface) if Surface is not None else None
    model = Model(cv.crease_curves(Creases), surface, context["units"], "hops")
    result = fold(model, Divisions, Mode, _develop_settings(Iterations), _unfold_settings(MaxIterations))
    mountain, valley, _ = cv.pattern_lines(result, rhino3dm)
    report = dict(result.report)
    failures = check_limits(report, report["mode"])
    report.update(passed=not failures, failures=failures)
    outputs = {
        "Folded": cv.mesh_to_rhino(result.folded, result.faces, rhino3dm),
        "Flat": cv.mesh_to_rhino(result.flat, result.faces, rhino3dm),
        "Mountain": mountain,
        "Valley": valley,
        "Report": cv.json_text(report),
    }
    return outputs, _unconverged(report)


def endpoints():
    """The server's components, in listing order."""
    return [
        Endpoint(
            "/curvefold/develop",
            "CurveFold Develop",
            "CFDevelop",
            "Developable folded strip mesh between crease curves (Planarize, OnCurve, EqualLength, Anchor).",
            [_CREASES, _DIVISIONS, _MODE, _ITERATIONS, _SURFACE],
            [
                _FOLDED_OUT,
                Param("Curve", "Rulings", "L", "Line elements across the strips.", "list"),
                Param("Number", "AngleSums", "A", "Sum of corner angles at every vertex, radians.", "list"),
                _REPORT,
            ],
            solve_develop,
        ),
        Endpoint(
            "/curvefold/unfold",
            "CurveFold Unfold",
            "CFUnfold",
            "Flat pattern of a folded strip mesh (OnPlane, Length, Hinge, OnCurve; Zombie solver).",
            [_FOLDED_IN, _MODE, _MAX_ITERATIONS],
            [
                _FLAT,
                _MOUNTAIN,
                _VALLEY,
                Param("Curve", "Boundary", "B", "Boundary loops, outer first.", "list"),
                _REPORT,
            ],
            solve_unfold,
        ),
        Endpoint(
            "/curvefold/validate",
            "CurveFold Validate",
            "CFValidate",
            "Developability, isometry and fidelity figures of a folded mesh and its flat pattern, judged.",
            [
                _FOLDED_IN,
                Param("Mesh", "Flat", "P", "Flat pattern from /curvefold/unfold."),
                Param("Curve", "Creases", "C", "Design crease curves, for the fidelity figures.", "list", True),
                _MODE,
            ],
            [
                _REPORT,
                Param("Number", "Deviation", "D", "Per-vertex |folded - flat angle sum|, degrees.", "list"),
                Param("Boolean", "Passed", "OK", "True when every judged figure meets its limit."),
            ],
            solve_validate,
        ),
        Endpoint(
            "/curvefold/pipeline",
            "CurveFold Pipeline",
            "CurveFold",
            "The whole run: creases in, folded mesh, flat pattern, mountain and valley creases and report out.",
            [_CREASES, _DIVISIONS, _MODE, _ITERATIONS, _MAX_ITERATIONS, _SURFACE],
            [_FOLDED_OUT, _FLAT, _MOUNTAIN, _VALLEY, _REPORT],
            solve_pipeline,
        ),
    ]


# --------------------------------------------------------------------------- the /solve protocol


def _path_key(path):
    """Sort key of a data-tree path such as ``"{0;1}"`` or ``"0"``."""
    try:
        return tuple(int(part) for part in str(path).strip("{}").split(";"))
    except ValueError:
        raise HopsError(400, f"data-tree path {path!r} is not a path like {{0}} or {{0;1}}") from None


def _branch_items(value, name):
    """Every item of an input's data tree, branch by branch in path order."""
    tree = value.get("InnerTree")
    if not isinstance(tree, dict):
        raise HopsError(400, f"input {name} has no InnerTree object; send {{path: [items]}}")
    items = []
    for path in sorted(tree, key=_path_key):
        branch = tree[path]
        if not isinstance(branch, list):
            raise HopsError(400, f"input {name} branch {path} is not a list of items")
        items.extend(branch)
    return items


def _json_data(item, name):
    """The value of an item: its ``data`` parsed when it is JSON text (Hops sends JSON text)."""
    if not isinstance(item, dict) or "data" not in item:
        raise HopsError(400, f"an item of input {name} has no data; send {{'type': ..., 'data': ...}}")
    data = item["data"]
    if isinstance(data, str):
        try:
            return json.loads(data)
        except ValueError:
            return data
    return data


def _decode_item(param, item, index):
    """One input item as a Python or rhino3dm value."""
    value = _json_data(item, param.name)
    where = f"input {param.name} item {index}"
    if param.kind in _GEOMETRY:
        try:
            geometry = rhino3dm.CommonObject.Decode(value) if isinstance(value, dict) else None
        except Exception:
            geometry = None
        if not isinstance(geometry, _GEOMETRY[param.kind]):
            got = type(geometry).__name__ if geometry is not None else "not decodable geometry"
            raise HopsError(400, f"{where} is {got}; send a Rhino {param.kind.lower()} encoded as JSON")
        return geometry
    if param.kind == "Text":
        return value if isinstance(value, str) else json.dumps(value)
    if param.kind == "Boolean":
        if isinstance(value, bool):
            return value
        if str(value).lower() in ("true", "false"):
            return str(value).lower() == "true"
        raise HopsError(400, f"{where} is {value!r}; send true or false")
    return _number(param, value, where)


def _number(param, value, where):
    try:
        number = float(value)
    except (TypeError, ValueError):
        number = math.nan
    if isinstance(value, bool) or not math.isfinite(number):
        raise HopsError(400, f"{where} is {value!r}; send a finite {param.kind.lower()}")
    if param.kind == "Integer":
        if number != int(number):
            raise HopsError(400, f"{where} is {value!r}; send a whole number")
        return int(number)
    return number


def _inputs(endpoint, request):
    """The handler's keyword arguments from a request's ``values``."""
    values = request.get("values")
    if not isinstance(values, list):
        raise HopsError(400, "the request has no 'values' list; send the inputs as Hops does")
    given = {}
    for value in values:
        if not isinstance(value, dict) or not isinstance(value.get("ParamName"), str):
            raise HopsError(400, "an entry of 'values' has no ParamName; send {'ParamName': ..., 'InnerTree': ...}")
        given[value["ParamName"]] = value
    arguments = {}
    for param in endpoint.inputs:
        items = _branch_items(given[param.name], param.name) if param.name in given else []
        if not items:
            if not param.optional:
                raise HopsError(400, f"input {param.name} is missing; send it ({param.description})")
            arguments[param.name] = param.default
            continue
        decoded = [_decode_item(param, item, i) for i, item in enumerate(items)]
        if param.access == "item" and len(decoded) > 1:
            raise HopsError(400, f"input {param.name} takes one item, got {len(decoded)}; send a single value")
        arguments[param.name] = decoded if param.access == "list" else decoded[0]
    return arguments


def _encode(param, value, hs):
    """One output item as ``{"type", "data"}`` (ghhops-server's result types and JSON text)."""
    result_type = getattr(hs, _HOPS_CLASS[param.kind]).result_type
    if param.kind in _GEOMETRY:
        return {"type": result_type, "data": json.dumps(value.Encode())}
    if param.kind == "Number":
        value = float(value)
    elif param.kind == "Integer":
        value = int(value)
    elif param.kind == "Boolean":
        value = bool(value)
    return {"type": result_type, "data": json.dumps(value)}


class HopsApp:
    """The server's logic, without sockets: ``handle(method, path, body) -> (status, JSON-ready payload)``.

    Parameters
    ----------
    components : list of Endpoint, optional
        Default :func:`endpoints`.
    """

    def __init__(self, components=None):
        self.hs = ghhops()
        self.components = {e.uri: e for e in (components or endpoints())}
        self.metadata = {uri: e.metadata(self.hs) for uri, e in self.components.items()}

    def handle(self, method, path, body=b""):
        """Answer one HTTP request.

        Returns
        -------
        status : int
        payload : dict or list
            Metadata, a solve answer, or ``{"values": [], "errors": [message], "warnings": []}``.
        """
        try:
            return 200, self._route(method, urlsplit(path).path, body)
        except HopsError as error:
            return error.status, _error(str(error))
        except InputError as error:
            return 400, _error(str(error))
        except Exception as error:
            LOG.exception("Hops request %s %s failed", method, path)
            return 500, _error(f"the server failed on this request ({type(error).__name__}: {error})")

    def _route(self, method, path, body):
        path = "/" + path.strip("/")
        if method in ("GET", "HEAD"):
            if path == "/solve":
                raise HopsError(405, "GET /solve is not allowed; POST the request to /solve")
            if path in self.metadata:
                return self.metadata[path]
            listed = [data for uri, data in self.metadata.items() if path == "/" or uri.startswith(path + "/")]
            if not listed:
                raise HopsError(404, f"no component at {path}; GET / lists them")
            return listed
        if method != "POST":
            raise HopsError(405, f"{method} is not allowed; GET a component or POST to /solve")
        request = _parse(body)
        if path == "/solve":
            pointer = request.get("pointer")
            if not isinstance(pointer, str) or not pointer:
                raise HopsError(400, "the request has no 'pointer'; name the component, such as curvefold/develop")
            path = "/" + urlsplit(pointer).path.strip("/")
        endpoint = self.components.get(path)
        if endpoint is None:
            raise HopsError(404, f"no component at {path}; GET / lists them")
        return self.solve(endpoint, request)

    def solve(self, endpoint, request):
        """Run a component on a parsed request; the Hops answer."""
        context = {"units": request.get("modelunits") or "Meters"}
        outputs, warnings = endpoint.handler(context, **_inputs(endpoint, request))
        values = []
        for param in endpoint.outputs:
            value = outputs[param.name]
            items = value if param.access == "list" else [value]
            values.append({"ParamName": param.name, "InnerTree": {"0": [_encode(param, v, self.hs) for v in items]}})
        return {"values": values, "errors": [], "warnings": list(warnings)}


def _error(message):
    return {"values": [], "errors": [message], "warnings": []}


def _parse(body):
    try:
        request = json.loads(body.decode("utf-8") if isinstance(body, bytes) else body)
    except (UnicodeDecodeError, ValueError) as error:
        raise HopsError(400, f"the request body is not JSON ({error}); send the Hops solve request") from None
    if not isinstance(request, dict):
        raise HopsError(400, "the request body is not a JSON object; send the Hops solve request")
    return request


# --------------------------------------------------------------------------- HTTP


class _Handler(BaseHTTPRequestHandler):
    """Reads one request, asks the server's :class:`HopsApp`, writes JSON."""

    timeout = 120

    def do_GET(self):
        self._answer(*self.server.app.handle("GET", self.path))

    def do_HEAD(self):
        self._answer(*self.server.app.handle("HEAD", self.path), body=False)

    def do_POST(self):
        length = self.headers.get("Content-Length")
        if length is None or not length.strip().isdigit():
            self._answer(411, _error("the request has no Content-Length; send the body with its length"))
            return
        if int(length) > MAX_BODY:
            self._answer(413, _error(f"the request body exceeds {MAX_BODY} bytes; send fewer or smaller inputs"))
            return
        body = self.rfile.read(int(length))
        self._answer(*self.server.app.handle("POST", self.path, body))

    def _answer(self, status, payload, body=True):
        data = json.dumps(payload).encode("utf-8")
        self.send_response(status)
        self.send_header("Content-Type", "application/json")
        self.send_header("Content-Length", str(len(data)))
        self.end_headers()
        if body:
            self.wfile.write(data)

    def log_message(self, format, *args):
        LOG.debug("%s %s", self.address_string(), format % args)


class HopsServer(ThreadingHTTPServer):
    """A threading HTTP server (one thread per request) around a :class:`HopsApp`."""

    daemon_threads = True

    def __init__(self, address, app):
        self.app = app
        super().__init__(address, _Handler)

    def handle_error(self, request, client_address):
        """A connection that failed (such as a client gone mid-answer) is logged, not printed."""
        LOG.debug("connection from %s failed", client_address, exc_info=True)


def create_app():
    """The Hops application: every component, ready to answer (:class:`HopsApp`)."""
    return HopsApp()


def make_server(host="127.0.0.1", port=5000, app=None):
    """A :class:`HopsServer` bound to ``host:port`` (port 0 picks a free one), not yet serving.

    Raises
    ------
    InputError
        When the address cannot be bound.
    """
    app = app or create_app()
    try:
        return HopsServer((host, int(port)), app)
    except OSError as error:
        raise InputError(f"cannot listen on {host}:{port} ({error.strerror or error}); choose another --port") from None


def serve(host="127.0.0.1", port=5000):
    """Serve the Hops components until interrupted (Ctrl+C), printing one line saying where."""
    server = make_server(host, port)
    bound_host, bound_port = server.server_address[:2]
    print(f"curvefold Hops server listening on http://{bound_host}:{bound_port}/ (Ctrl+C stops it)", flush=True)
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        server.server_close()
