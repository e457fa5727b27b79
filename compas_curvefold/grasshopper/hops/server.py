"""The Hops server: the pipeline's stages as Hops components for Grasshopper (Rhino 7 and 8) and Rhino.Compute.

Endpoints, each a Hops component (paste ``http://<host>:<port>/curvefold/<name>``
into a Hops component's Path):

* ``/curvefold/develop``: Creases, Divisions, Mode, Iterations, Surface ->
  Folded, Rulings, AngleSums, Report;
* ``/curvefold/unfold``: Folded, Mode, MaxIterations -> Flat, Mountain,
  Valley, Boundary, Report;
* ``/curvefold/validate``: Folded, Flat, Creases, Mode -> Report, Deviation, Passed;
* ``/curvefold/pipeline``: Creases, Divisions, Mode, Iterations,
  MaxIterations, Surface -> Folded, Flat, Mountain, Valley, Report;
* ``/curvefold/pattern``: Pattern, Surface -> Curves, Rectangle, Senses, Creases;
* ``/curvefold/sweep``: Creases, Surface, Params, Samples, Seed, Divisions,
  Engine -> Table, Best, Folded, Flat, Mountain, Valley, Report.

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
for an unknown component, 405 for another method, 415 without Content-Type
application/json, 403 for a Host other than the bound address, 503 when the
queue is full, 500 for a failure of the server itself) and the server keeps
serving; every answer is JSON.  Work is bounded for a shared office machine:
a request may ask at most ``endpoints.BUDGET`` (Divisions, Iterations, their
product with the vertices, memory), a solve runs at most :data:`SOLVE_SECONDS`,
:data:`WORKERS` solves run at once with :data:`QUEUE` waiting, at most
:data:`MAX_CONNECTIONS` connections are open and slow clients time out.
Nothing is printed per request and the root logger is left alone.
Geometry is rhino3dm's, so meshes come back with float32 vertices.
"""

import json
import logging
import socket
import threading
import time
from http.server import BaseHTTPRequestHandler
from http.server import ThreadingHTTPServer
from urllib.parse import urlsplit

from threadpoolctl import threadpool_limits

from compas_curvefold.errors import InputError
from compas_curvefold.grasshopper.hops.endpoints import endpoints
from compas_curvefold.grasshopper.hops.protocol import HopsError
from compas_curvefold.grasshopper.hops.protocol import _encode
from compas_curvefold.grasshopper.hops.protocol import _inputs
from compas_curvefold.grasshopper.hops.protocol import ghhops

LOG = logging.getLogger(__name__)


MAX_BODY = 16 * 2**20
"""Largest request body accepted, bytes."""

WORKERS = 2
"""Solves run at once; more wait in the queue."""

QUEUE = 8
"""Solves waiting for a worker; one more is answered 503 at once."""

MAX_CONNECTIONS = 64
"""Open connections at once; one more is closed unanswered (each holds a thread)."""

SOCKET_SECONDS = 10
"""Longest wait for any read from a client (headers, body), seconds."""

BODY_SECONDS = 60
"""Longest time to receive a whole request body, seconds."""

SOLVE_SECONDS = 300
"""Wall-clock limit of one solve, seconds; the solve is stopped at its next progress report beyond it."""

MAX_ERROR = 400
"""Longest error message sent, characters (a long input echoed in an error is cut)."""

_LOCAL_HOSTS = {"127.0.0.1", "localhost", "::1"}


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

    def handle(self, method, path, body=b"", headers=None):
        """Answer one HTTP request.

        Parameters
        ----------
        method, path : str
        body : bytes
        headers : mapping, optional
            The request's headers; a POST needs ``Content-Type: application/json``.

        Returns
        -------
        status : int
        payload : dict or list
            Metadata, a solve answer, or ``{"values": [], "errors": [message], "warnings": []}``.
        """
        try:
            if method == "POST" and headers is not None:
                kind = (headers.get("Content-Type") or "").split(";")[0].strip().lower()
                if kind != "application/json":
                    raise HopsError(415, "the request is not Content-Type application/json; send the Hops JSON request")
            return 200, self._route(method, urlsplit(path).path, body)
        except HopsError as error:
            return error.status, _error(str(error))
        except InputError as error:
            return 400, _error(str(error))
        except MemoryError:
            return 503, _error("the server ran out of memory on this request; ask for fewer Divisions or creases")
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
        """Run a component on a parsed request; the Hops answer.

        The solve stops with HTTP 400 at its first progress report past :data:`SOLVE_SECONDS`.
        """
        units = request.get("modelunits") or "Meters"
        if not isinstance(units, str):
            raise HopsError(400, "modelunits is not a unit name; send a name such as Meters")
        context = {"units": units, "progress": _deadline(SOLVE_SECONDS)}
        outputs, warnings = endpoint.handler(context, **_inputs(endpoint, request))
        values = []
        for param in endpoint.outputs:
            value = outputs[param.name]
            items = value if param.access == "list" else [value]
            values.append({"ParamName": param.name, "InnerTree": {"0": [_encode(param, v, self.hs) for v in items]}})
        return {"values": values, "errors": [], "warnings": list(warnings)}


def _deadline(seconds):
    """A ``progress(stage, i, total)`` that stops a solve running longer than ``seconds``."""
    stop = time.monotonic() + seconds

    def progress(stage, i, total):
        if time.monotonic() > stop:
            raise InputError(
                f"the solve ran longer than the server's {seconds} s limit (at {stage} {i} of {total}); ask for "
                f"fewer Divisions or Iterations"
            )

    return progress


def _error(message):
    message = str(message)
    if len(message) > MAX_ERROR:
        tail = f"... ({len(message)} characters)"
        message = message[: MAX_ERROR - len(tail)] + tail
    return {"values": [], "errors": [message], "warnings": []}


def _parse(body):
    try:
        request = json.loads(body.decode("utf-8") if isinstance(body, bytes) else body)
    except RecursionError:
        raise HopsError(400, "the request body nests too deeply; send the Hops solve request") from None
    except (UnicodeDecodeError, ValueError) as error:
        raise HopsError(400, f"the request body is not JSON ({error}); send the Hops solve request") from None
    if not isinstance(request, dict):
        raise HopsError(400, "the request body is not a JSON object; send the Hops solve request")
    return request


class _Handler(BaseHTTPRequestHandler):
    """Reads one request, asks the server's :class:`HopsApp`, writes JSON (for every status)."""

    timeout = SOCKET_SECONDS

    def handle_one_request(self):
        """One request; while its request line and headers are awaited the connection may be evicted."""
        self.server.awaiting(self.connection, True)
        try:
            super().handle_one_request()
        finally:
            self.server.awaiting(self.connection, False)

    def parse_request(self):
        try:
            return super().parse_request()
        finally:
            self.server.awaiting(self.connection, False)

    def do_GET(self):
        if self._host_allowed():
            self._answer(*self.server.app.handle("GET", self.path))

    def do_HEAD(self):
        if self._host_allowed():
            self._answer(*self.server.app.handle("HEAD", self.path), body=False)

    def do_POST(self):
        if not self._host_allowed():
            return
        length = self.headers.get("Content-Length")
        if length is None:
            self._answer(411, _error("the request has no Content-Length; send the body with its length"))
            return
        if not length.strip().isdigit():
            self.close_connection = True
            self._answer(400, _error("the request's Content-Length is not a number of bytes; send a valid one"))
            return
        if int(length) > MAX_BODY:
            self.close_connection = True
            self._answer(413, _error(f"the request body exceeds {MAX_BODY} bytes; send fewer or smaller inputs"))
            return
        body = self._body(int(length))
        if body is None:
            return
        if not self.server.queue.acquire(blocking=False):
            self._answer(503, _error(f"the server is busy ({WORKERS + QUEUE} solves running or waiting); try later"))
            return
        try:
            with self.server.workers:
                answer = self.server.app.handle("POST", self.path, body, self.headers)
        finally:
            self.server.queue.release()
        del body
        self._answer(*answer)

    def _not_allowed(self):
        self._answer(405, _error(f"{self.command} is not allowed; GET a component or POST to /solve"))

    do_PUT = do_DELETE = do_PATCH = do_OPTIONS = _not_allowed

    def _body(self, length):
        """The request body, read within :data:`BODY_SECONDS`; None (answered 408) when the client is too slow."""
        stop, chunks, got = time.monotonic() + BODY_SECONDS, [], 0
        while got < length:
            chunk = self.rfile.read(min(length - got, 2**16))
            if not chunk or time.monotonic() > stop:
                self.close_connection = True
                if chunk:
                    self._answer(408, _error(f"the request body took longer than {BODY_SECONDS} s; send it faster"))
                return None
            chunks.append(chunk)
            got += len(chunk)
        return b"".join(chunks)

    def _host_allowed(self):
        """True when the Host header names the address served (a web page elsewhere cannot start jobs)."""
        allowed = self.server.allowed_hosts
        host = (self.headers.get("Host") or "").strip().lower()
        name = host[1:].split("]")[0] if host.startswith("[") else host.rsplit(":", 1)[0] if ":" in host else host
        if allowed is None or name in allowed:
            return True
        self.close_connection = True
        self._answer(403, _error(f"Host {host[:60]!r} is not this server's address; connect to it directly"))
        return False

    def send_error(self, code, message=None, explain=None):
        """http.server's own errors (bad request line, unsupported method, long headers) as JSON."""
        self.close_connection = True
        self._answer(code, _error(message or explain or "bad request"))

    def _answer(self, status, payload, body=True):
        data = json.dumps(payload).encode("utf-8")
        self.send_response(status)
        self.send_header("Content-Type", "application/json")
        self.send_header("Content-Length", str(len(data)))
        if self.close_connection:
            self.send_header("Connection", "close")
        self.end_headers()
        if body:
            self.wfile.write(data)

    def log_message(self, format, *args):
        LOG.debug("%s %s", self.address_string(), format % args)


class HopsServer(ThreadingHTTPServer):
    """A threading HTTP server around a :class:`HopsApp`, bounded for a shared machine.

    At most :data:`MAX_CONNECTIONS` connections (a thread each; at the cap, the one waiting
    longest for its headers is dropped for a newcomer), :data:`WORKERS`
    solves at once with :data:`QUEUE` more waiting (503 beyond), a Host header
    naming the bound address (any, when bound to all interfaces).
    """

    daemon_threads = True
    request_queue_size = MAX_CONNECTIONS

    def __init__(self, address, app):
        self.app = app
        self.workers = threading.BoundedSemaphore(WORKERS)
        self.queue = threading.BoundedSemaphore(WORKERS + QUEUE)
        self.connections = threading.BoundedSemaphore(MAX_CONNECTIONS)
        self._awaiting = {}
        self._lock = threading.Lock()
        host = str(address[0]).lower()
        self.allowed_hosts = None if host in ("", "0.0.0.0", "::") else _LOCAL_HOSTS | {host}
        super().__init__(address, _Handler)

    def awaiting(self, connection, waiting):
        """Note that a connection is (or is no longer) waiting for a request's headers."""
        with self._lock:
            if waiting:
                self._awaiting[connection] = time.monotonic()
            else:
                self._awaiting.pop(connection, None)

    def _evict_slowest(self):
        """Drop the connection that has waited longest for its headers (a slow or idle client)."""
        with self._lock:
            if not self._awaiting:
                return
            connection = min(self._awaiting, key=self._awaiting.get)
            del self._awaiting[connection]
        try:
            connection.shutdown(socket.SHUT_RDWR)
        except OSError:
            pass

    def process_request(self, request, client_address):
        """Serve a connection in a thread; at :data:`MAX_CONNECTIONS`, first drop the slowest one waiting.

        A client that sends its request at once is served while slow clients hold every slot: each
        newcomer evicts the connection that has waited longest for its headers, or is closed when
        every open connection is busy with a request.
        """
        if not self.connections.acquire(blocking=False):
            self._evict_slowest()
            if not self.connections.acquire(timeout=1.0):
                self.shutdown_request(request)
                return
        try:
            super().process_request(request, client_address)
        except Exception:
            self.connections.release()
            raise

    def process_request_thread(self, request, client_address):
        """Serve one connection in its worker thread, then release its slot."""
        try:
            super().process_request_thread(request, client_address)
        finally:
            self.connections.release()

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
    except (OSError, OverflowError) as error:
        reason = getattr(error, "strerror", None) or error
        raise InputError(f"cannot listen on {host}:{port} ({reason}); choose another --port") from None


def serve(host="127.0.0.1", port=5000):
    """Serve the Hops components until interrupted (Ctrl+C), printing one line saying where."""
    server = make_server(host, port)
    bound_host, bound_port = server.server_address[:2]
    print(f"curvefold Hops server listening on http://{bound_host}:{bound_port}/ (Ctrl+C stops it)", flush=True)
    try:
        serve_until_stopped(server)
    except KeyboardInterrupt:
        pass
    finally:
        server.server_close()


def serve_until_stopped(server):
    """``server.serve_forever()`` with the BLAS thread pools held to one thread until it returns; main thread.

    Every solve holds BLAS to one thread
    (:func:`~compas_curvefold.exact.linalg.one_blas_thread`), but in a
    request's thread that limit does not hold: OpenBLAS keeps the main
    thread's setting once the main thread has made one, and otherwise the
    limit is the process's, so of two solves running at once the first to
    end gives the second back every thread.  Held here, in the main thread,
    around all requests, the limit holds for each of them.
    """
    with threadpool_limits(limits=1, user_api="blas"):
        server.serve_forever()
