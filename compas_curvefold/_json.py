"""JSON-ready copies of reports and attributes: numpy to Python types, non-finite floats to null."""

import math

import numpy as np


def json_ready(value):
    """A copy of ``value`` that ``json.dumps(..., allow_nan=False)`` accepts.

    Dicts (keys as ``str``), lists, tuples and numpy arrays are copied item by
    item (a finite numeric array at once, with ``tolist``), numpy scalars
    become Python numbers, and NaN and infinities become None: strict JSON has
    no NaN, and a reader must see "no value", never a number.
    """
    if isinstance(value, dict):
        return {str(key): json_ready(item) for key, item in value.items()}
    if isinstance(value, np.ndarray) and value.dtype.kind in "biuf" and np.all(np.isfinite(value)):
        return value.tolist()
    if isinstance(value, (list, tuple, np.ndarray)):
        return [json_ready(item) for item in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value
