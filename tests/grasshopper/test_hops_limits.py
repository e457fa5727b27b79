"""The Hops server bounded for a shared machine (issue #11 §3), on a real socket on 127.0.0.1.

Work budgets per request, JSON for every status, Content-Type and Host checks,
truncated errors, the solve queue and the connection cap; and a bounded soak:
slow clients, big bodies and a huge-Divisions request while a valid request
keeps being answered.
"""

import http.client
import json
import socket
import statistics
import threading
import time

import pytest
from helpers.hops_requests import HOPS_DATA
from helpers.hops_requests import item
from helpers.hops_requests import tree

from compas_curvefold.grasshopper.hops import server as hops
from compas_curvefold.grasshopper.hops.endpoints import BUDGET
from compas_curvefold.grasshopper.hops.server import make_server

pytest.importorskip("ghhops_server")


@pytest.fixture(scope="module")
def httpd():
    httpd = make_server("127.0.0.1", 0)
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    yield httpd
    httpd.shutdown()
    httpd.server_close()


def request(httpd, method="GET", path="/", body=None, headers=None, timeout=60):
    """(status, parsed JSON answer) of one request on a fresh connection."""
    connection = http.client.HTTPConnection("127.0.0.1", httpd.server_address[1], timeout=timeout)
    try:
        connection.request(method, path, body=body, headers={"Content-Type": "application/json", **(headers or {})})
        answer = connection.getresponse()
        assert answer.getheader("Content-Type") == "application/json"
        return answer.status, json.loads(answer.read() or b"null")
    finally:
        connection.close()


def develop_with(recording="develop", **values):
    """A recorded request with inputs replaced: name=(type, data JSON text)."""
    body = json.loads((HOPS_DATA / f"{recording}.json").read_text())
    body["values"] = [v for v in body["values"] if v["ParamName"] not in values]
    body["values"] += [tree(name, [item(*value)]) for name, value in values.items()]
    return json.dumps(body).encode()


@pytest.mark.parametrize(
    "values, words",
    [
        ({"Divisions": ("System.Int32", "1000000")}, f"at most {BUDGET.max_divisions}"),
        ({"Iterations": ("System.Int32", "1000000000")}, f"at most {BUDGET.max_iterations}"),
        ({"Divisions": ("System.Int32", "500"), "Iterations": ("System.Int32", "90000")}, "vertex-iterations"),
        ({"recording": "pipeline", "Divisions": ("System.Int32", "1000000")}, f"at most {BUDGET.max_divisions}"),
        ({"recording": "unfold", "MaxIterations": ("System.Int32", "1000000000")}, f"at most {BUDGET.max_iterations}"),
    ],
)
def test_a_request_beyond_the_work_budget_is_refused_at_once_with_the_reason(httpd, values, words):
    clock = time.perf_counter()
    status, answer = request(httpd, "POST", "/solve", develop_with(**values))
    assert status == 400 and words in answer["errors"][0]
    assert time.perf_counter() - clock < 5


@pytest.mark.parametrize("recording", ["develop", "pipeline"])
def test_a_solve_past_the_wall_clock_limit_is_stopped_with_the_reason(httpd, recording, monkeypatch):
    monkeypatch.setattr(hops, "SOLVE_SECONDS", 0.0)  # every progress report is past the limit
    status, answer = request(httpd, "POST", "/solve", develop_with(recording))
    assert status == 400 and "ran longer than the server's 0.0 s limit" in answer["errors"][0]
    monkeypatch.undo()
    status, answer = request(httpd, "POST", "/solve", develop_with(recording))
    assert status == 200 and answer["errors"] == []


def test_every_status_is_json(httpd):
    assert request(httpd, "PUT", "/solve", b"{}")[0] == 405
    assert request(httpd, "DELETE", "/")[0] == 405
    status, answer = request(httpd, "BREW", "/")
    assert status == 501 and answer["errors"]
    assert request(httpd, "GET", "/nowhere")[0] == 404


def test_content_type_and_host_are_checked(httpd):
    body = (HOPS_DATA / "develop.json").read_bytes()
    status, answer = request(httpd, "POST", "/solve", body, {"Content-Type": "text/plain"})
    assert status == 415 and "application/json" in answer["errors"][0]
    status, answer = request(httpd, "POST", "/solve", body, {"Host": "evil.example:5000"})
    assert status == 403 and "evil.example" in answer["errors"][0]
    assert request(httpd, "GET", "/", headers={"Host": f"localhost:{httpd.server_address[1]}"})[0] == 200


def test_malformed_content_length_deep_json_and_long_inputs_get_short_json_errors(httpd):
    connection = http.client.HTTPConnection("127.0.0.1", httpd.server_address[1], timeout=30)
    connection.putrequest("POST", "/solve")
    connection.putheader("Content-Type", "application/json")
    connection.putheader("Content-Length", "12abc")
    connection.endheaders()
    answer = connection.getresponse()
    assert answer.status == 400 and "Content-Length" in json.loads(answer.read())["errors"][0]
    connection.close()
    status, answer = request(httpd, "POST", "/solve", b"[" * 100_000 + b"]" * 100_000)
    assert status == 400 and "nests too deeply" in answer["errors"][0]
    status, answer = request(httpd, "POST", "/solve", develop_with(Mode=("System.String", json.dumps("x" * 10**6))))
    assert status == 400 and len(answer["errors"][0]) <= hops.MAX_ERROR


def test_a_full_queue_answers_503_and_frees_again(httpd):
    taken = 0
    while httpd.queue.acquire(blocking=False):
        taken += 1
    try:
        status, answer = request(httpd, "POST", "/solve", (HOPS_DATA / "develop.json").read_bytes())
        assert taken == hops.WORKERS + hops.QUEUE and status == 503 and "busy" in answer["errors"][0]
    finally:
        for _ in range(taken):
            httpd.queue.release()
    assert request(httpd, "POST", "/solve", (HOPS_DATA / "develop.json").read_bytes())[0] == 200


def _slow_client(port, held):
    """A client that sends half its headers and then nothing, until closed or dropped by the server."""
    sock = socket.create_connection(("127.0.0.1", port), timeout=2)
    sock.sendall(b"POST /solve HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Len")
    held.append(sock)


def test_soak_slow_clients_big_bodies_and_huge_divisions_stay_bounded(httpd):
    """300 slow clients, 4 big bodies and a huge-Divisions request at once; bounded, stops by itself.

    The slow clients hold every connection slot; each newcomer evicts the one that has waited
    longest for its headers, so a valid solve is still answered, as fast as when idle.
    """
    port = httpd.server_address[1]
    valid = (HOPS_DATA / "develop.json").read_bytes()

    def solve_seconds():
        clock = time.perf_counter()
        assert request(httpd, "POST", "/solve", valid)[0] == 200
        return time.perf_counter() - clock

    idle = statistics.median(solve_seconds() for _ in range(3))
    held = []
    for _ in range(300):
        _slow_client(port, held)
    try:
        assert len(held) == 300 and threading.active_count() < hops.MAX_CONNECTIONS + 20
        big = b'{"pointer": "curvefold/develop", "values": "' + b"x" * (hops.MAX_BODY - 100) + b'"}'
        huge = develop_with(Divisions=("System.Int32", "1000000"))
        assert [request(httpd, "POST", "/solve", body)[0] for body in [big] * 4 + [huge]] == [400] * 5
        loaded = statistics.median(solve_seconds() for _ in range(3))
        assert threading.active_count() < hops.MAX_CONNECTIONS + 20
    finally:
        for sock in held:
            sock.close()
    print(f"soak: a valid solve idle {idle * 1e3:.0f} ms, with 300 slow clients {loaded * 1e3:.0f} ms")
    assert loaded < 2 * idle
