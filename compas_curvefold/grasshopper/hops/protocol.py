"""The Hops protocol: component metadata, inputs decoded from trees, outputs encoded (as ghhops-server 1.5.5)."""

import json
import logging
import math
from dataclasses import dataclass
from typing import Any
from typing import Callable
from typing import List

import rhino3dm

from compas_curvefold.errors import InputError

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
