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
from http.server import BaseHTTPRequestHandler
from http.server import ThreadingHTTPServer
from urllib.parse import urlsplit

from compas_curvefold.errors import InputError
from compas_curvefold.grasshopper.hops.endpoints import endpoints
from compas_curvefold.grasshopper.hops.protocol import HopsError
from compas_curvefold.grasshopper.hops.protocol import _encode
from compas_curvefold.grasshopper.hops.protocol import _inputs
from compas_curvefold.grasshopper.hops.protocol import ghhops

LOG = logging.getLogger(__name__)


MAX_BODY = 64 * 2**20
"""Largest request body accepted, bytes."""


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
