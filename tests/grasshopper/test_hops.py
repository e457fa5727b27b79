"""The Hops server on a real socket: recorded Hops requests, malformed ones, trees, defaults, concurrency.

The server runs in a thread on 127.0.0.1 (a free port); requests are the
recorded ones in ``data/hops/`` (``tests/hops_requests.py`` writes them from
real rhino3dm geometry) and variations of them.
"""

import copy
import http.client
import json
import logging
import re
import signal
import subprocess
import sys
import threading
import urllib.error
import urllib.request

import numpy as np
import pytest
import rhino3dm
import threadpoolctl
from helpers.hops_requests import DIVISIONS
from helpers.hops_requests import HOPS_DATA
from helpers.hops_requests import ITERATIONS
from helpers.hops_requests import MAX_ITERATIONS
from helpers.hops_requests import geometry_item
from helpers.hops_requests import item
from helpers.hops_requests import tree

from compas_curvefold.errors import InputError
from compas_curvefold.exact.linalg import one_blas_thread
from compas_curvefold.geometry.curves import prepare_creases
from compas_curvefold.grasshopper import exchange as cv
from compas_curvefold.grasshopper.hops.server import make_server
from compas_curvefold.grasshopper.hops.server import serve_until_stopped
from compas_curvefold.kangaroo.develop import DevelopSettings
from compas_curvefold.kangaroo.unfold import UnfoldSettings
from compas_curvefold.metrics.measures import corner_angle_sums
from compas_curvefold.metrics.measures import edge_length_drift
from compas_curvefold.pipeline.fold import fold
from compas_curvefold.pipeline.model import Model

pytest.importorskip("ghhops_server")

COUNT = 7
N_VERTICES, N_FACES = COUNT * (DIVISIONS + 1), (COUNT - 1) * DIVISIONS


def call(url, method="GET", body=None):
    """(status, parsed JSON answer, Content-Type) of one HTTP request."""
    request = urllib.request.Request(url, data=body, method=method, headers={"Content-Type": "application/json"})
    try:
        with urllib.request.urlopen(request, timeout=120) as answer:
            return answer.status, json.loads(answer.read() or b"null"), answer.headers["Content-Type"]
    except urllib.error.HTTPError as error:
        return error.code, json.loads(error.read()), error.headers["Content-Type"]


def solve(server, body):
    status, answer, _ = call(server + "/solve", "POST", body if isinstance(body, bytes) else json.dumps(body).encode())
    return status, answer


def recorded(name):
    return json.loads((HOPS_DATA / f"{name}.json").read_text())


def decoded(items):
    """Hops items as Python values and rhino3dm geometry."""
    values = []
    for entry in items:
        data = json.loads(entry["data"])
        values.append(rhino3dm.CommonObject.Decode(data) if entry["type"].startswith("Rhino.Geometry") else data)
    return values


def outputs(answer):
    """Output name -> decoded items (every output is on branch 0)."""
    return {v["ParamName"]: decoded(v["InnerTree"]["0"]) for v in answer["values"]}


def inputs(body):
    """Input name -> decoded items of a request."""
    return {v["ParamName"]: decoded([i for b in v["InnerTree"].values() for i in b]) for v in body["values"]}


def report(answer):
    return json.loads(outputs(answer)["Report"][0])


def numbers(mapping):
    return {k: v for k, v in mapping.items() if isinstance(v, float) and "seconds" not in k}


def with_value(body, name, value):
    """A copy of a request with input ``name`` replaced (or removed when ``value`` is None)."""
    body = copy.deepcopy(body)
    body["values"] = [v for v in body["values"] if v["ParamName"] != name]
    if value is not None:
        body["values"].append(value)
    return body


# --------------------------------------------------------------------------- metadata


def test_root_lists_every_component(server):
    status, listing, content_type = call(server + "/")
    assert status == 200 and content_type == "application/json"
    names = ("develop", "unfold", "validate", "pipeline", "layout", "pattern", "sweep")
    assert [c["Uri"] for c in listing] == [f"/curvefold/{n}" for n in names]
    status, below, _ = call(server + "/curvefold")
    assert status == 200 and below == listing


def test_component_metadata_is_what_hops_reads(server):
    status, meta, _ = call(server + "/curvefold/pipeline")
    assert status == 200
    assert (meta["Category"], meta["Subcategory"]) == ("CurveFold", "Hops")
    by_name = {p["Name"]: p for p in meta["Inputs"]}
    assert list(by_name) == ["Creases", "Divisions", "Mode", "Iterations", "MaxIterations", "Surface"]
    assert by_name["Creases"]["ParamType"] == "Curve" and by_name["Creases"]["AtMost"] == 2147483647
    assert by_name["Creases"]["AtLeast"] == 1 and by_name["Surface"]["AtLeast"] == 0
    assert by_name["Divisions"]["Default"] == 32 and by_name["Mode"]["Default"] == "exact"
    assert [p["Name"] for p in meta["Outputs"]] == ["Folded", "Flat", "Mountain", "Valley", "Report"]
    assert all(p["Description"] for p in meta["Inputs"] + meta["Outputs"])


# --------------------------------------------------------------------------- recorded requests


@pytest.fixture(scope="module")
def develop_answer(server):
    status, answer = solve(server, recorded("develop"))
    assert status == 200, answer
    return answer


def test_recorded_develop(develop_answer):
    given = inputs(recorded("develop"))
    expected, _ = cv.strip_from_compas(
        cv.develop_strips(cv.crease_curves(given["Creases"]), DIVISIONS, "kangaroo", DevelopSettings(ITERATIONS))
    )
    out = outputs(develop_answer)
    (mesh,) = out["Folded"]
    vertices, faces = cv.mesh_arrays(mesh)
    assert np.array_equal(faces, expected.faces)
    assert np.allclose(vertices, expected.vertices, rtol=0, atol=1e-6)
    assert len(out["Rulings"]) == (COUNT - 1) * (DIVISIONS - 1)
    assert np.allclose(out["AngleSums"], corner_angle_sums(expected.vertices, expected.faces), rtol=1e-12)
    figures = report(develop_answer)
    assert (figures["vertices"], figures["faces"], figures["iterations"]) == (N_VERTICES, N_FACES, ITERATIONS)
    assert figures["planarity_gain"] == pytest.approx(figures["baseline_planarity_max"] / figures["planarity_max"])
    assert develop_answer["errors"] == []


def test_recorded_unfold(server):
    body = recorded("unfold")
    status, answer = solve(server, body)
    assert status == 200, answer
    (folded,) = inputs(body)["Folded"]
    out = outputs(answer)
    (flat,) = out["Flat"]
    folded_xyz, faces = cv.mesh_arrays(folded)
    flat_xyz, flat_faces = cv.mesh_arrays(flat)
    assert np.array_equal(faces, flat_faces) and np.all(flat_xyz[:, 2] == 0.0)
    strip = cv.strip_from_arrays(folded_xyz, faces)
    drift = edge_length_drift(folded_xyz, flat_xyz[:, :2], strip.edges).max()
    figures = report(answer)
    assert figures["edge_length_drift_max"] == pytest.approx(drift, rel=1e-4)
    assert sum(c.PointCount - 1 for c in out["Mountain"] + out["Valley"]) == (COUNT - 2) * DIVISIONS
    assert len(out["Boundary"]) == 1
    assert (figures["converged"] is False) == any("MaxIterations" in w for w in answer["warnings"])


def test_recorded_validate(server):
    body = recorded("validate")
    status, answer = solve(server, body)
    assert status == 200, answer
    out = outputs(answer)
    figures = report(answer)
    assert out["Passed"] == [figures["passed"]] and figures["passed"] == (figures["failures"] == [])
    assert len(out["Deviation"]) == N_VERTICES
    given = inputs(body)
    folded = cv.strip_to_compas(cv.strip_from_arrays(*cv.mesh_arrays(given["Folded"][0])))
    flat = cv.strip_to_compas(cv.strip_from_arrays(*cv.mesh_arrays(given["Flat"][0])))
    design = [c.points for c in prepare_creases(cv.crease_curves(given["Creases"]))]
    expected = cv.result_from_strips(folded, flat, design).report
    assert numbers(figures) == pytest.approx(numbers(expected), rel=1e-12, abs=1e-15)
    assert figures["crease_deviation_max"] is not None


def test_recorded_pipeline_equals_the_library(server):
    body = recorded("pipeline")
    status, answer = solve(server, body)
    assert status == 200, answer
    given = inputs(body)
    model = Model(cv.crease_curves(given["Creases"]), cv.target_surface(given["Surface"][0]))
    expected = fold(
        model, DIVISIONS, "kangaroo", DevelopSettings(ITERATIONS), UnfoldSettings(max_iterations=MAX_ITERATIONS)
    )
    figures = report(answer)
    assert numbers(figures) == pytest.approx(numbers(expected.report), rel=1e-9, abs=1e-12)
    out = outputs(answer)
    assert len(out["Folded"][0].Vertices) == len(out["Flat"][0].Vertices) == N_VERTICES
    assert figures["passed"] == (figures["failures"] == [])


# --------------------------------------------------------------------------- trees and defaults


def test_inputs_on_other_branches_and_compute_style_items(server, develop_answer):
    body = recorded("develop")
    creases = next(v for v in body["values"] if v["ParamName"] == "Creases")["InnerTree"]["{0}"]
    body = with_value(
        body, "Creases", {"ParamName": "Creases", "InnerTree": {"{0;10}": creases[3:], "{0;2}": creases[:3]}}
    )
    body = with_value(body, "Divisions", {"ParamName": "Divisions", "InnerTree": {"0": [{"data": DIVISIONS}]}})
    body = with_value(body, "Mode", tree("Mode", [item("System.String", "kangaroo")], "{1;0;0}"))
    status, answer = solve(server, body)
    assert status == 200, answer
    assert outputs(answer)["Folded"][0].Encode() == outputs(develop_answer)["Folded"][0].Encode()


def test_optional_inputs_may_be_omitted(server, develop_answer):
    body = with_value(recorded("develop"), "Surface", None)
    status, answer = solve(server, body)
    assert status == 200, answer
    assert report(answer)["mode"] == "kangaroo"
    assert outputs(answer)["Folded"][0].Encode() == outputs(develop_answer)["Folded"][0].Encode()
    status, answer = solve(server, with_value(body, "Mode", None))
    assert status == 200, answer
    assert report(answer)["mode"] == "exact"


def test_a_component_uri_solves_directly(server):
    status, answer, _ = call(server + "/curvefold/develop", "POST", json.dumps(recorded("develop")).encode())
    assert status == 200 and len(outputs(answer)["Rulings"]) == (COUNT - 1) * (DIVISIONS - 1)


# --------------------------------------------------------------------------- malformed requests


def _one_quad_mesh():
    mesh = rhino3dm.Mesh()
    for x, y in ((0, 0), (1, 0), (1, 1), (0, 1)):
        mesh.Vertices.Add(x, y, 0)
    mesh.Faces.AddFace(0, 1, 2, 3)
    return mesh


def _line():
    return rhino3dm.LineCurve(rhino3dm.Point3d(0, 0, 0), rhino3dm.Point3d(1, 0, 0))


def _develop_with(name, value):
    return json.dumps(with_value(recorded("develop"), name, value)).encode()


MALFORMED = {
    "not json": (b"{not json", 400, "not JSON"),
    "empty body": (b"", 400, "not JSON"),
    "not utf-8": (b"\xff\xfe{", 400, "not JSON"),
    "a list": (b"[1, 2]", 400, "not a JSON object"),
    "no pointer": (b'{"values": []}', 400, "no 'pointer'"),
    "unknown pointer": (b'{"pointer": "curvefold/origami", "values": []}', 404, "no component"),
    "values not a list": (b'{"pointer": "curvefold/develop", "values": {}}', 400, "no 'values' list"),
    "no ParamName": (b'{"pointer": "curvefold/develop", "values": [{}]}', 400, "no ParamName"),
    "no creases": (lambda: _develop_with("Creases", None), 400, "input Creases is missing"),
    "no InnerTree": (lambda: _develop_with("Divisions", {"ParamName": "Divisions"}), 400, "no InnerTree"),
    "bad path": (
        lambda: _develop_with("Divisions", tree("Divisions", [item("System.Int32", "4")], "{a}")),
        400,
        "data-tree path",
    ),
    "no data": (lambda: _develop_with("Divisions", tree("Divisions", [{"type": "System.Int32"}])), 400, "has no data"),
    "words for a number": (
        lambda: _develop_with("Divisions", tree("Divisions", [item("System.Int32", '"twelve"')])),
        400,
        "Divisions item 0",
    ),
    "a fraction for an integer": (
        lambda: _develop_with("Divisions", tree("Divisions", [item("System.Int32", "12.5")])),
        400,
        "whole number",
    ),
    "two items for one": (
        lambda: _develop_with("Divisions", tree("Divisions", [item("System.Int32", "4"), item("System.Int32", "5")])),
        400,
        "takes one item",
    ),
    "not geometry": (
        lambda: _develop_with("Creases", tree("Creases", [item("Rhino.Geometry.Curve", '{"a": 1}')])),
        400,
        "not decodable geometry",
    ),
    "a mesh for a curve": (
        lambda: _develop_with("Creases", tree("Creases", [geometry_item(_one_quad_mesh())])),
        400,
        "is Mesh",
    ),
    "one crease": (lambda: _develop_with("Creases", tree("Creases", [geometry_item(_line())])), 400, "at least two"),
    "unknown mode": (
        lambda: _develop_with("Mode", tree("Mode", [item("System.String", '"origami"')])),
        400,
        "unknown mode",
    ),
    "a mesh that is no strip": (
        lambda: json.dumps(
            with_value(recorded("unfold"), "Folded", tree("Folded", [geometry_item(_one_quad_mesh())]))
        ).encode(),
        400,
        "not a strip mesh",
    ),
}


@pytest.mark.parametrize("case", list(MALFORMED))
def test_malformed_requests_get_a_json_error_and_the_server_keeps_serving(server, case):
    body, expected_status, words = MALFORMED[case]
    status, answer = solve(server, body() if callable(body) else body)
    assert status == expected_status
    assert answer["values"] == [] and len(answer["errors"]) == 1 and words in answer["errors"][0]
    assert call(server + "/")[0] == 200


def test_http_errors(server):
    status, answer, content_type = call(server + "/solve")
    assert status == 405 and content_type == "application/json" and answer["errors"]
    assert call(server + "/nowhere")[0] == 404
    assert call(server + "/", "HEAD")[0] == 200
    host, port = server[len("http://") :].split(":")
    connection = http.client.HTTPConnection(host, int(port), timeout=30)
    connection.putrequest("POST", "/solve")
    connection.endheaders()
    answer = connection.getresponse()
    assert answer.status == 411 and "Content-Length" in json.loads(answer.read())["errors"][0]
    connection.close()


def test_a_busy_port_is_an_input_error(server):
    port = int(server.rsplit(":", 1)[1])
    with pytest.raises(InputError, match="cannot listen on 127.0.0.1"):
        make_server("127.0.0.1", port)


# --------------------------------------------------------------------------- concurrency and quiet


def test_several_clients_at_once(server, develop_answer):
    clients = 4
    barrier = threading.Barrier(clients)
    answers = [None] * clients

    def client(i):
        barrier.wait()
        answers[i] = solve(server, recorded("develop"))

    threads = [threading.Thread(target=client, args=(i,)) for i in range(clients)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=120)
    assert [status for status, _ in answers] == [200] * clients
    expected = outputs(develop_answer)["Folded"][0].Encode()
    assert all(outputs(answer)["Folded"][0].Encode() == expected for _, answer in answers)


def blas_threads():
    return max(pool["num_threads"] for pool in threadpoolctl.threadpool_info() if pool["user_api"] == "blas")


def second_of_two_overlapping_solves():
    """BLAS threads the second of two solves sees once the first, begun before it, has ended."""
    first_in, second_in, first_out = threading.Event(), threading.Event(), threading.Event()
    seen = []

    @one_blas_thread
    def first():
        first_in.set()
        second_in.wait(10)

    @one_blas_thread
    def second():
        second_in.set()
        first_out.wait(10)
        seen.append(blas_threads())

    def run_first():
        first()
        first_out.set()

    def run_second():
        first_in.wait(10)
        second()

    threads = [threading.Thread(target=run_first), threading.Thread(target=run_second)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=30)
    return seen[0]


def test_concurrent_solves_keep_blas_on_one_thread_while_the_server_serves():
    """The server's loop, in the main thread as ``serve`` runs it, holds BLAS to one thread for every request."""
    default = blas_threads()
    if default > 1:  # without it, the second of two solves runs on every thread once the first has ended
        assert second_of_two_overlapping_solves() == default
    server = make_server("127.0.0.1", 0)
    seen = []

    def client():
        try:
            seen.append(call(f"http://127.0.0.1:{server.server_address[1]}/")[0])
            seen.extend([blas_threads(), second_of_two_overlapping_solves()])
        finally:
            server.shutdown()

    before = blas_threads()
    checking = threading.Thread(target=client)
    checking.start()
    serve_until_stopped(server)
    checking.join(timeout=30)
    server.server_close()
    assert seen == [200, 1, 1]
    assert blas_threads() == before  # given back when the server stops


def test_serving_prints_nothing(server, capfd):
    capfd.readouterr()
    assert solve(server, recorded("develop"))[0] == 200
    assert solve(server, b"{not json")[0] == 400
    assert capfd.readouterr() == ("", "")


def test_serve_says_where_it_listens_leaves_logging_alone_and_stops_on_interrupt():
    code = (
        "import logging\n"
        "from compas_curvefold.grasshopper.hops.server import serve\n"
        "serve('127.0.0.1', 0)\n"
        "root = logging.getLogger()\n"
        "print(root.level, len(root.handlers), logging.getLogger('Hops').getEffectiveLevel())\n"
    )
    process = subprocess.Popen(
        [sys.executable, "-c", code],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),  # a background job starts with it ignored
    )
    try:
        line = process.stdout.readline()
        match = re.search(r"http://127\.0\.0\.1:(\d+)/", line)
        assert match, line
        url = f"http://127.0.0.1:{match.group(1)}"
        status, listing, _ = call(url + "/")
        assert status == 200 and len(listing) == 7
        assert solve(url, recorded("develop"))[0] == 200
        process.send_signal(signal.SIGINT)
        assert process.wait(timeout=30) == 0
        assert process.stdout.read().split() == [str(logging.WARNING), "0", str(logging.WARNING)]
        assert process.stderr.read() == ""
    finally:
        if process.poll() is None:
            process.kill()
        process.stdout.close()
        process.stderr.close()


def test_units_come_from_the_request(server):
    body = recorded("unfold")
    body["modelunits"] = "Millimeters"
    status, answer = solve(server, body)
    assert status == 200 and report(answer)["units"] == "Millimeters"


# --------------------------------------------------------------------------- layout


def layout_request(surface, **numbers):
    """A /curvefold/layout request: the surface as rhino3dm NURBS, the other inputs as numbers."""
    from helpers.hops_requests import request

    values = [tree("Surface", [geometry_item(cv.surface_to_rhino(surface.to_nurbs(), rhino3dm))])]
    for name, value in numbers.items():
        kind = "System.Int32" if isinstance(value, int) else "System.Double"
        values.append(tree(name, [item(kind, json.dumps(value))]))
    return request("/curvefold/layout", values)


def test_layout_from_a_surface_alone(server):
    from compas_curvefold.geometry.surfaces import HyparSurface

    status, answer = solve(server, layout_request(HyparSurface(1.0, 0.3, "corners"), Creases=4, Divisions=8))
    assert status == 200, answer
    curves = outputs(answer)["Creases"]
    assert len(curves) == 6 and all(isinstance(c, rhino3dm.Curve) for c in curves)
    figures = report(answer)
    assert figures["curves"] == 6 and figures["settings"]["creases"] == 4 and figures["refined"]["converged"]


def test_layout_of_a_dome_is_refused_with_the_reason(server):
    from compas_curvefold.geometry.surfaces import bump

    status, answer = solve(server, layout_request(bump(1.0, 0.3), Creases=4, Divisions=8))
    assert status == 400 and "dome-like" in json.dumps(answer)
