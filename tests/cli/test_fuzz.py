"""Fuzzing the command line with mutated real files (issue #11 §6).

Inputs are the shipped ``data/*.3dm`` cases, a real Rhino 8 file
(``tests/data/rhino8/file3dm_stuff.3dm``) and a real ``pattern.fold``, mutated
by hypothesis: byte flips, truncations, scaled, moved and non-finite geometry,
odd paths; FOLD files also by replacing any value with any JSON value.  Each
case runs ``curvefold`` in a subprocess with a time and memory limit
(:mod:`helpers.fuzz`) and must exit 0, 1 or 2, print one ``error:`` line on
bad input and no traceback, leave nothing behind and its input unchanged.

The default run is small (a few cases per test).  A long run, with the counts
of every case written as JSON lines::

    CURVEFOLD_FUZZ_CASES=300 CURVEFOLD_FUZZ_LOG=fuzz.jsonl pytest tests/cli/test_fuzz.py -p no:cacheprovider
"""

import json
import math
import os
import shutil
import tempfile
from pathlib import Path

import rhino3dm
from helpers.fab_fixtures import cylinder_fold
from helpers.fuzz import CASES
from helpers.fuzz import run_case
from helpers.mutations import transformed_3dm
from hypothesis import HealthCheck
from hypothesis import given
from hypothesis import settings
from hypothesis import strategies as st

from compas_curvefold.io.fold import write_fold
from compas_curvefold.io.outputs import default_writers
from compas_curvefold.pipeline.cases import DATA

SOURCES = sorted(str(p) for p in Path(DATA).glob("*.3dm")) + [
    str(Path(__file__).parents[1] / "data" / "rhino8" / "file3dm_stuff.3dm")
]
OUTPUTS = tuple(default_writers())
RUN = ["--out", "out", "--divisions", "6", "--quiet"]


def _settings(default):
    return settings(
        max_examples=CASES or default,
        deadline=None,
        database=None,
        suppress_health_check=list(HealthCheck),
    )


def _flip(data, draw):
    data = bytearray(data)
    for _ in range(draw(st.integers(1, 8))):
        data[draw(st.integers(0, len(data) - 1))] = draw(st.integers(0, 255))
    return bytes(data)


def _non_finite(source, target, value):
    model = rhino3dm.File3dm.Read(source)
    for obj in model.Objects:
        geometry = obj.Geometry
        if isinstance(geometry, rhino3dm.NurbsCurve):
            geometry.Points[0] = rhino3dm.Point4d(value, 0.0, 0.0, 1.0)
            break
    model.Write(target, 8)


@st.composite
def mutated_3dm(draw):
    """(label, file name, writer(folder)) of a mutated .3dm input."""
    source = draw(st.sampled_from(SOURCES))
    kind = draw(st.sampled_from(["flip", "truncate", "scale", "offset", "non-finite", "odd name", "duplicate"]))
    name = "model.3dm"
    data = Path(source).read_bytes()
    label = f"{kind} {os.path.basename(source)}"
    if kind == "flip":
        data = _flip(data, draw)
    elif kind == "truncate":
        data = data[: draw(st.integers(0, len(data) - 1))]
    elif kind == "duplicate":
        start = draw(st.integers(0, len(data) - 1))
        data = data[:start] + data[start : start + draw(st.integers(1, 4096))] + data[start:]
    elif kind == "odd name":
        name = draw(st.sampled_from(["a b.3dm", "ünïcödé.3dm", "-model.3dm", "m\udcff.3dm", "x" * 200 + ".3dm"]))
    exponent = draw(st.integers(-200, 200))

    def write(folder):
        path = os.path.join(folder, name)
        if kind == "scale":
            transformed_3dm(source, path, scale=10.0**exponent)
        elif kind == "offset":
            transformed_3dm(source, path, offset=(10.0 ** abs(exponent), 0.0, 0.0))
        elif kind == "non-finite":
            _non_finite(source, path, draw(st.sampled_from([math.inf, -math.inf, math.nan, 1e308])))
        else:
            with open(os.fsencode(path), "wb") as stream:
                stream.write(data)
        return name

    return f"{label} 1e{exponent}" if kind in ("scale", "offset") else label, write


@given(case=mutated_3dm())
@_settings(4)
def test_run_on_mutated_3dm_files(case):
    label, write = case
    with tempfile.TemporaryDirectory() as folder:
        name = write(folder)
        outcome = run_case(label, folder, [name], ["run", name, *RUN], OUTPUTS)
    assert outcome.ok, outcome


_FOLD = {}


def _fold_source():
    if "text" not in _FOLD:
        with tempfile.TemporaryDirectory() as folder:
            path = os.path.join(folder, "pattern.fold")
            write_fold(path, cylinder_fold(divisions=8))
            _FOLD["text"] = Path(path).read_text()
    return _FOLD["text"]


JSON = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-(10**30), 10**30)
    | st.floats(allow_nan=False)
    | st.sampled_from([1e308, -1e308, 1e300, 0.0])
    | st.text(max_size=20),
    lambda children: st.lists(children, max_size=4) | st.dictionaries(st.text(max_size=8), children, max_size=4),
    max_leaves=12,
)


def _paths(value, prefix=()):
    """Every (path, value) inside a JSON document, at most a few hundred."""
    found = [prefix]
    if isinstance(value, dict):
        for key, item in value.items():
            found += _paths(item, prefix + (key,))
    elif isinstance(value, list):
        for index in sorted({0, len(value) // 2, len(value) - 1} & set(range(len(value)))):
            found += _paths(value[index], prefix + (index,))
    return found


@st.composite
def mutated_fold(draw):
    """(label, text) of a mutated pattern.fold."""
    text = _fold_source()
    kind = draw(st.sampled_from(["flip", "truncate", "replace", "delete"]))
    if kind == "flip":
        return kind, _flip(text.encode(), draw)
    if kind == "truncate":
        return kind, text.encode()[: draw(st.integers(0, len(text) - 1))]
    document = json.loads(text)
    path = draw(st.sampled_from(_paths(document)[1:]))
    parent = document
    for key in path[:-1]:
        parent = parent[key]
    if kind == "delete":
        del parent[path[-1]]
    else:
        parent[path[-1]] = draw(JSON)
    return f"{kind} {'/'.join(map(str, path))}", json.dumps(document).encode()


@given(case=mutated_fold())
@_settings(6)
def test_validate_on_mutated_fold_files(case):
    label, data = case
    with tempfile.TemporaryDirectory() as folder:
        Path(folder, "pattern.fold").write_bytes(data)
        outcome = run_case(label, folder, ["pattern.fold"], ["validate", "pattern.fold"])
    assert outcome.ok, outcome


def test_odd_paths():
    """A folder, a FIFO and a missing file named like inputs; each an error line, nothing left."""
    with tempfile.TemporaryDirectory() as folder:
        os.mkdir(os.path.join(folder, "folder.3dm"))
        os.mkfifo(os.path.join(folder, "pipe.3dm"))
        shutil.copy(SOURCES[0], os.path.join(folder, "ok.3dm"))
        for argv in (["run", "folder.3dm"], ["run", "pipe.3dm"], ["run", "missing.3dm"], ["validate", "pipe.3dm"]):
            outcome = run_case(" ".join(argv), folder, ["folder.3dm", "pipe.3dm", "ok.3dm"], [*argv, *RUN[:2]])
            assert outcome.ok and outcome.code == 2, outcome
