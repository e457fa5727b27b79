"""``report.json``: the harness figures, inputs and settings, and the per-iteration history, as strict JSON."""

from compas_curvefold._json import json_ready


def write_report_json(path, result):
    """``report.json``: the metrics, inputs and settings, and the per-iteration history (NaN written as null)."""
    import json

    with open(path, "w") as f:
        json.dump(json_ready({**result.report, "history": result.history}), f, indent=1, allow_nan=False)
