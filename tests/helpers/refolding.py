"""Rabbit Ear (npm ``rabbit-ear``), an independent FOLD consumer, refolding our crease patterns.

``ear.graph.makeVerticesCoordsFolded(fold, [0])`` folds the flat crease
pattern of a FOLD file from its ``edges_foldAngle`` alone; comparing the
result with our folded frame after the best rigid motion checks the fold
angles, their signs and the face orientation without trusting our code.
"""

import json
import shutil
import subprocess

import numpy as np
import pytest

VERSION = "0.9.32"

REFOLD_SCRIPT = """
import fs from "fs";
import ear from "rabbit-ear";
const fold = JSON.parse(fs.readFileSync(process.argv[2], "utf8"));
fs.writeFileSync(process.argv[3], JSON.stringify(ear.graph.makeVerticesCoordsFolded(fold, [0])));
"""


def install(folder):
    """Install rabbit-ear into ``folder`` with a refold script, or skip the test."""
    if shutil.which("node") is None or shutil.which("npm") is None:
        pytest.skip("node and npm are needed to refold with Rabbit Ear")
    try:
        subprocess.run(
            ["npm", "install", "--prefix", str(folder), "--no-audit", "--no-fund", f"rabbit-ear@{VERSION}"],
            check=True,
            capture_output=True,
            timeout=300,
        )
    except (subprocess.CalledProcessError, subprocess.TimeoutExpired) as error:
        pytest.skip(f"npm could not install rabbit-ear@{VERSION}: {error}")
    (folder / "refold.mjs").write_text(REFOLD_SCRIPT)
    return folder


def refold(folder, path):
    """Folded vertex positions (n, 3) that Rabbit Ear computes from the FOLD file at ``path``."""
    target = path.with_suffix(".refolded.json")
    subprocess.run(
        ["node", "refold.mjs", str(path), str(target)], cwd=folder, check=True, capture_output=True, timeout=120
    )
    return np.asarray(json.loads(target.read_text()), dtype=float)


def kabsch_residual(moving, fixed):
    """Max distance between point sets after the best proper rigid motion of ``moving`` onto ``fixed``."""
    a, b = moving - moving.mean(axis=0), fixed - fixed.mean(axis=0)
    u, _, vt = np.linalg.svd(a.T @ b)
    d = np.sign(np.linalg.det(vt.T @ u.T))
    rotation = vt.T @ np.diag([1.0, 1.0, d]) @ u.T
    return float(np.linalg.norm(a @ rotation.T - b, axis=1).max())
