"""Stored results of every built-in case in both modes, to pin results across refactors.

``python tests/helpers/stored_results.py`` writes ``tests/data/stored_results.npz`` from the
current code: the folded and flat coordinates and the main harness figures of
``fold(case_model(name), divisions=DIVISIONS, mode=mode)``, and for ``kangaroo-fixed`` the Kangaroo
mode with the fixed schedule (``adaptive=False`` in both solves).  Regenerate it only in a commit
whose purpose is to change results, and say so there.
"""

import json
import pathlib

import numpy as np

STORE = pathlib.Path(__file__).resolve().parents[1] / "data" / "stored_results.npz"
DIVISIONS = 12
MODES = ("kangaroo", "kangaroo-fixed", "exact")
CASES = (
    "hypar-arcs",
    "hypar-waves",
    "hypar-rings",
    "saddle-waves",
    "bump-rings",
    "bump-arcs",
    "saddle-bump-arcs",
    "cylinder-waves",
)
"""The cases pinned (the built-in cases when results were first stored)."""
FIGURES = ("planarity_max", "angle_defect_max", "edge_length_drift_max", "crease_deviation_max", "iterations")


def compute(name, mode):
    """Folded (n, 3), flat (n, 2) and figures of one case in one mode."""
    from compas_curvefold.kangaroo.develop import DevelopSettings
    from compas_curvefold.kangaroo.unfold import UnfoldSettings
    from compas_curvefold.pipeline.cases import case_model
    from compas_curvefold.pipeline.fold import fold

    if mode == "kangaroo-fixed":
        fixed = {"develop_settings": DevelopSettings(adaptive=False), "unfold_settings": UnfoldSettings(adaptive=False)}
        result = fold(case_model(name), divisions=DIVISIONS, mode="kangaroo", **fixed)
    else:
        result = fold(case_model(name), divisions=DIVISIONS, mode=mode)
    return result.folded, result.flat, {key: result.report[key] for key in FIGURES}


def write():
    """Compute every case in both modes and store them."""
    arrays, figures = {}, {}
    for name in CASES:
        for mode in MODES:
            folded, flat, numbers = compute(name, mode)
            arrays[f"{name}/{mode}/folded"], arrays[f"{name}/{mode}/flat"] = folded, flat
            figures[f"{name}/{mode}"] = numbers
    meta = {"numpy": np.__version__, "figures": figures}
    np.savez_compressed(STORE, meta=np.array(json.dumps(meta)), **arrays)


def load():
    """The stored arrays (dict of key -> array) and the metadata (numpy version, figures)."""
    with np.load(STORE) as data:
        arrays = {key: data[key] for key in data.files if key != "meta"}
        meta = json.loads(str(data["meta"]))
    return arrays, meta


if __name__ == "__main__":
    write()
    print(f"wrote {STORE}")
