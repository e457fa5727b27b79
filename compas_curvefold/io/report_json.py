"""``report.json``: the harness figures, inputs and settings, and the per-iteration history, as strict JSON."""

import math

import numpy as np


def write_report_json(path, result):
    """``report.json``: the metrics, inputs and settings, and the per-iteration history."""
    import json

    with open(path, "w") as f:
        json.dump({**_plain(result.report), "history": result.history}, f, indent=1)


def _plain(value):
    """A JSON-ready copy of a report value: numpy to Python types, non-finite floats to None."""
    if isinstance(value, dict):
        return {str(key): _plain(item) for key, item in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [_plain(item) for item in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value
