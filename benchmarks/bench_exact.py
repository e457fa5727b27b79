"""Time the exact solve, and compare its residual-versus-time with other solvers on the same meshes.

Run ``python benchmarks/bench_exact.py`` (``--help`` for sizes).  It prints

* the linear algebra of the solve on the same meshes: every KKT and
  projection system one exact solve factorises (recorded as it runs), at 6
  arcs x 128, 512 and 2048 divisions, factorised and solved again with
  SuperLU (the previous path and the baseline), with qdldl's LDL^T reusing
  one symbolic analysis per pattern (the solve's default) and with a fresh
  qdldl analysis every time: seconds and the speed-up over SuperLU;
* the exact solve on the reference design (the surface of ``cases.REFERENCE``
  with 6 concentric arcs, 32 divisions), on the same design at growing divisions
  up to a large case (6 arcs x 20480 divisions, 123k vertices, by default;
  ``--large-divisions`` sets it) and with 25 arcs, each in a fresh process so
  that its peak memory is its own: vertices, seconds, levels and iterations,
  the developability figures, the drift, the worst crease deviation and the
  process's maximum resident set, with the seconds per vertex as a ratio to
  the reference run; up to ``--superlu-up-to`` vertices each size runs with
  both factorisations (``ExactSettings.factorisation``), with the end-to-end
  speed-up of qdldl over SuperLU (the two take paths that differ by
  round-off, so their iterations may differ too);
* the time each solver needs to bring the developability residual -- the
  larger of ``metrics`` planarity max and angle-defect max -- below 1e-4,
  1e-8 and 1e-10 on the reference strip mesh: exact mode, the Kangaroo mirror
  (``develop.develop``), ``scipy.optimize.least_squares`` with a
  finite-difference Jacobian on the sparsity pattern (``jac_sparsity``; the
  naive baseline: the same constraints as penalty residuals next to the same
  closeness residuals) and ShapeOp (``compas_shapeop``: planarity and
  closeness only; skipped when it does not import), with ratios against the
  baseline measured in the same run;
* the exact pipeline on the built-in cases (``fold(..., mode="exact")``):
  developability, drift, overlaps, crease deviation, iterations, seconds and
  the limits of ``metrics.check_limits(report, "exact")`` it misses;

and writes ``bench_exact.png`` (residual versus time) next to the script.
"""

import argparse
import os
import subprocess
import sys
import time

import numpy as np
import scipy.sparse as sp
from scipy.optimize import least_squares

from compas_curvefold import metrics
from compas_curvefold import pipeline
from compas_curvefold.exact import phases
from compas_curvefold.exact.constraints import Constraints
from compas_curvefold.exact.levels import develop_exact
from compas_curvefold.exact.linalg import Factoriser
from compas_curvefold.exact.objective import Objective
from compas_curvefold.exact.settings import ExactSettings
from compas_curvefold.geometry import pattern
from compas_curvefold.geometry.curves import CreaseCurve
from compas_curvefold.geometry.curves import prepare_creases
from compas_curvefold.kangaroo.develop import DevelopSettings
from compas_curvefold.kangaroo.develop import develop
from compas_curvefold.mesh.strip import strip_mesh
from compas_curvefold.metrics.measures import angle_defects
from compas_curvefold.metrics.measures import face_planarity
from compas_curvefold.pipeline import cases
from compas_curvefold.pipeline.fold import fold

THRESHOLDS = (1e-4, 1e-8, 1e-10)


ARCS = 6
"""Concentric arcs of the reference design on the surface of ``cases.REFERENCE``."""


def hypar_arcs(count, divisions):
    """The reference design: the straight-edged hypar of the reference case with ``count`` concentric arcs."""
    surface = cases.CASES[cases.REFERENCE].surface()
    curves = prepare_creases(pipeline.model_from_pattern(surface, pattern.concentric_arcs(count=count)).curves)
    return strip_mesh(curves, divisions), curves, surface


def residual(x, faces):
    """The developability residual: max of planarity max and angle-defect max (metrics definitions)."""
    return max(float(face_planarity(x, faces).max()), float(np.nanmax(angle_defects(x, faces))))


def time_to(trace, threshold):
    """First time (s) at which a (times, residuals) trace is at or below threshold, or None."""
    for t, value in zip(*trace):
        if value <= threshold:
            return t
    return None


# --------------------------------------------------------------------------- solvers


def run_exact(mesh, curves, surface):
    result = develop_exact(mesh, curves, surface)
    h = result.history
    values = np.maximum(h["planarity_max"], h["angle_defect_max"])
    return list(h["seconds"]), list(values)


def run_kangaroo(mesh, curves, iterations=4000):
    clock = time.perf_counter()
    stamps = []
    settings = DevelopSettings(iterations=iterations)
    solved = develop(mesh, curves, settings, progress=lambda i, total: stamps.append(time.perf_counter() - clock))
    h = solved.history
    times = [stamps[min(int(i), len(stamps) - 1)] for i in h["iteration"]]
    return times, list(np.maximum(h["planarity_max"], h["angle_defect_max"]))


def scaled_problem(mesh, curves):
    """Scaled positions, constraints and objective as the exact solve sets them up."""
    points = np.concatenate([c.points for c in curves])
    centre = 0.5 * (points.max(axis=0) + points.min(axis=0))
    diagonal = float(np.linalg.norm(np.ptp(points, axis=0)))
    x0 = (mesh.vertices - centre) / diagonal
    scaled = [CreaseCurve((c.points - centre) / diagonal, closed=c.closed) for c in curves]
    return x0, Constraints(mesh, x0), Objective(mesh, scaled, x0, ExactSettings(), None, None)


def run_least_squares(mesh, curves, penalty=1e3, budgets=(1, 2, 4, 8, 16, 32, 64, 128)):
    """The naive baseline: penalty least squares, finite differences on the Jacobian's sparsity pattern."""
    x0, constraints, objective = scaled_problem(mesh, curves)

    def fun(flat):
        x = flat.reshape(-1, 3)
        return np.concatenate([penalty * constraints(x, jacobian=False), objective(x, jacobian=False)])

    _, A = constraints(x0)
    _, J = objective(x0)
    sparsity = sp.vstack([A, J]).astype(bool).astype(int)
    times, values = [], []
    for budget in budgets:
        clock = time.perf_counter()
        solved = least_squares(
            fun,
            x0.ravel(),
            jac_sparsity=sparsity,
            method="trf",
            tr_solver="lsmr",
            max_nfev=budget,
            xtol=1e-15,
            ftol=1e-15,
            gtol=1e-15,
        )
        times.append(time.perf_counter() - clock)
        values.append(residual(solved.x.reshape(-1, 3), mesh.faces))
    return times, values


def run_shapeop(mesh, iterations=(1, 3, 10, 30, 100, 300, 1000)):
    """ShapeOp's plane + closeness constraints (no angle sums); None when compas_shapeop does not import."""
    try:
        from compas_shapeop.shapeop import Solver
    except ImportError as error:
        print(f"ShapeOp skipped: {error}")
        return None
    times, values = [], []
    for count in iterations:
        clock = time.perf_counter()
        solver = Solver()
        solver.points = mesh.vertices.copy()
        for face in mesh.faces.tolist():
            solver.add_plane_constraint(face, weight=1.0)
        for v in range(len(mesh.vertices)):
            solver.add_closeness_constraint(v, weight=1e-4)
        solver.init(dynamic=False, masses=1.0, damping=1.0, timestep=1.0)
        solver.solve(iterations=count)
        times.append(time.perf_counter() - clock)
        values.append(residual(np.asarray(solver.points), mesh.faces))
    return times, values


# --------------------------------------------------------------------------- reports


SIZE_SCRIPT = """
import resource, sys, time
import numpy as np
sys.path.insert(0, {here!r})
from bench_exact import hypar_arcs
from compas_curvefold.exact.levels import develop_exact
from compas_curvefold.exact.settings import ExactSettings
from compas_curvefold.metrics import angle_defects, edge_length_drift, face_planarity
from compas_curvefold.metrics.fidelity import crease_deviation_own, crease_polylines
mesh, curves, surface = hypar_arcs({count}, {divisions})
clock = time.perf_counter()
result = develop_exact(mesh, curves, surface, ExactSettings(factorisation={method!r}))
seconds = time.perf_counter() - clock
x = result.mesh.vertices
design = [c.points for c in curves]
diagonal = float(np.linalg.norm(np.ptp(np.concatenate(design), axis=0)))
polylines = crease_polylines(x, mesh.edges, mesh.edge_curve, len(design))
print(len(x), seconds, len(set(result.history["divisions"])), result.iterations, int(result.converged),
      face_planarity(x, mesh.faces).max(), np.nanmax(angle_defects(x, mesh.faces)),
      crease_deviation_own(polylines, design, diagonal)["crease_deviation_max"],
      edge_length_drift(x, result.flat, mesh.edges).max(), resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)
"""


def timed_solve(count, divisions, method="qdldl"):
    """The exact solve of ``hypar_arcs(count, divisions)`` in a fresh process: its figures (or ``failed``) as a dict."""
    here = os.path.dirname(os.path.abspath(__file__))
    script = SIZE_SCRIPT.format(here=here, count=count, divisions=divisions, method=method)
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    if run.returncode != 0:
        return {"failed": (run.stderr.strip().splitlines() or [f"exit {run.returncode}"])[-1]}
    output = run.stdout
    keys = (
        "vertices",
        "seconds",
        "levels",
        "iterations",
        "converged",
        "planarity",
        "defect",
        "deviation",
        "drift",
        "rss",
    )
    return dict(zip(keys, (float(v) for v in output.split())))


def size_table(sizes, superlu_up_to):
    """Seconds and memory of the exact solve against mesh size, per vertex as a ratio to the first size.

    Sizes up to ``superlu_up_to`` vertices run with SuperLU too; their
    qdldl row gives the end-to-end speed-up over it.
    """
    print(
        "\n| arcs x divisions | factorisation | vertices | seconds | speed-up over SuperLU | s / vertex (ratio) "
        "| levels | iterations | planarity | angle defect | drift | crease max | max RSS |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    base = None
    for count, divisions in sizes:
        vertices = count * (divisions + 1)
        methods = ("superlu", "qdldl") if vertices <= superlu_up_to else ("qdldl",)
        superlu = None
        for method in methods:
            row = timed_solve(count, divisions, method)
            if "failed" in row:
                print(f"| {count} x {divisions} | {method} | {vertices} | failed: {row['failed']} |")
                continue
            per_vertex = row["seconds"] / row["vertices"]
            superlu = row["seconds"] if method == "superlu" else superlu
            if method == "qdldl":
                base = base or per_vertex
            speed_up = f"{superlu / row['seconds']:.2f}x" if method == "qdldl" and superlu else "1 (baseline)"
            speed_up = speed_up if superlu else "-"
            ratio = f"{per_vertex / base:.2f}" if method == "qdldl" else "-"
            print(
                f"| {count} x {divisions} | {method} | {row['vertices']:.0f} | {row['seconds']:.2f} | {speed_up} "
                f"| {ratio} | {row['levels']:.0f} | {row['iterations']:.0f} | {row['planarity']:.1e} "
                f"| {row['defect']:.1e} | {row['drift']:.1e} | {100 * row['deviation']:.2f} % | {row['rss']:.0f} MiB |"
                + ("" if row["converged"] else " (not converged)")
            )


class _Recording(Factoriser):
    """A factoriser that keeps every system it is asked to factorise, with the level it belongs to."""

    systems = []

    def factor(self, kind, upper):
        _Recording.systems.append((id(self), kind, upper.copy()))  # the solve rewrites its values in place
        return super().factor(kind, upper)


def recorded_systems(count, divisions):
    """Every (level, kind, upper triangle) one exact solve of ``hypar_arcs(count, divisions)`` factorises, in order."""
    mesh, curves, surface = hypar_arcs(count, divisions)
    _Recording.systems = []
    phases.Factoriser, original = _Recording, phases.Factoriser
    try:
        develop_exact(mesh, curves, surface)
    finally:
        phases.Factoriser = original
    return len(mesh.vertices), _Recording.systems


def factorise_all(systems, method, reuse=True):
    """Seconds to factorise and solve every system, one factoriser per level (a new one per system without reuse)."""
    rng = np.random.default_rng(3)
    rhs = [rng.standard_normal(upper.shape[0]) for _, _, upper in systems]
    factorisers = {}
    clock = time.perf_counter()
    for (level, kind, upper), b in zip(systems, rhs):
        factoriser = factorisers.setdefault(level, Factoriser(method)) if reuse else Factoriser(method)
        factoriser.factor(kind, upper)(b)
    return time.perf_counter() - clock


def linear_algebra_table(count, divisions_list):
    """The solve's own KKT and projection systems, factorised by SuperLU and qdldl: seconds and speed-ups."""
    print(
        "\n| arcs x divisions | vertices | systems | SuperLU s | qdldl, one analysis per pattern: s (speed-up) "
        "| qdldl, analysis every time: s (speed-up) | largest system |"
    )
    print("|---|---|---|---|---|---|---|")
    for divisions in divisions_list:
        vertices, systems = recorded_systems(count, divisions)
        superlu = factorise_all(systems, "superlu")
        reused = factorise_all(systems, "qdldl")
        fresh = factorise_all(systems, "qdldl", reuse=False)
        largest = max(upper.shape[0] for _, _, upper in systems)
        print(
            f"| {count} x {divisions} | {vertices} | {len(systems)} | {superlu:.2f} | {reused:.2f} "
            f"({superlu / reused:.1f}x) | {fresh:.2f} ({superlu / fresh:.1f}x) | {largest} |"
        )


CASE_TABLE = tuple((name, 32) for name in cases.CASES)


def case_table():
    """The exact pipeline on the built-in cases: the developability and fidelity figures, and the limits missed."""
    header = ("case", "div", "planarity", "angle defect", "drift", "overlaps", "crease rms / max", "iterations")
    print("\n| " + " | ".join(header + ("seconds", "limits")) + " |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name, divisions in CASE_TABLE:
        report = fold(cases.case_model(name), divisions=divisions, mode="exact").report
        missed = [failure.split()[0] for failure in metrics.check_limits(report, "exact")]
        print(
            f"| {name} | {divisions} | {report['planarity_max']:.1e} | {report['angle_defect_max']:.1e} "
            f"| {report['edge_length_drift_max']:.1e} | {report['flat_overlaps']} "
            f"| {100 * report['crease_deviation_rms']:.2f} % / {100 * report['crease_deviation_max']:.2f} % "
            f"| {report['iterations']} | {report['exact_seconds']:.2f} | {', '.join(missed) or 'pass'} |"
        )


def comparison(count, divisions):
    mesh, curves, surface = hypar_arcs(count, divisions)
    traces = {
        "exact": run_exact(mesh, curves, surface),
        "kangaroo": run_kangaroo(mesh, curves),
        "least_squares (FD)": run_least_squares(mesh, curves),
    }
    shapeop = run_shapeop(mesh)
    if shapeop is not None:
        traces["shapeop"] = shapeop
    baseline = traces["least_squares (FD)"]
    print(f"\nresidual max(planarity, angle defect) on {len(mesh.vertices)} vertices: seconds to reach (ratio to FD)")
    print("| solver | " + " | ".join(f"{t:g}" for t in THRESHOLDS) + " | final |")
    print("|---|" + "---|" * (len(THRESHOLDS) + 1))
    for name, trace in traces.items():
        cells = []
        for threshold in THRESHOLDS:
            t, base = time_to(trace, threshold), time_to(baseline, threshold)
            if t is None:
                cells.append("not reached")
            elif base is None:
                cells.append(f"{t:.3g} (FD: not reached)")
            else:
                cells.append(f"{t:.3g} ({base / t:.1f}x)")
        print(f"| {name} | " + " | ".join(cells) + f" | {trace[1][-1]:.1e} |")
    plot(traces, os.path.join(os.path.dirname(os.path.abspath(__file__)), "bench_exact.png"), len(mesh.vertices))


def plot(traces, path, vertices):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(figsize=(7, 4.5))
    for name, (times, values) in traces.items():
        axes.loglog(np.maximum(times, 1e-4), np.maximum(values, 1e-17), marker=".", label=name)
    for threshold in THRESHOLDS:
        axes.axhline(threshold, color="grey", lw=0.5, ls="--")
    axes.set_xlabel("seconds")
    axes.set_ylabel("max(planarity, angle defect)")
    axes.set_title(f"developability residual vs time, reference case, {vertices} vertices")
    axes.legend()
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    print(f"wrote {path}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--large-curves", type=int, default=6, help="arcs of the large case")
    parser.add_argument("--large-divisions", type=int, default=20480, help="divisions of the large case")
    parser.add_argument("--skip-large", action="store_true", help="leave out the sizes above 10k vertices")
    parser.add_argument("--skip-cases", action="store_true", help="leave out the table of built-in cases")
    parser.add_argument(
        "--superlu-up-to", type=int, default=130_000, help="largest vertex count also solved with SuperLU"
    )
    args = parser.parse_args()
    linear_algebra_table(ARCS, (128, 512, 2048))
    sizes = [(ARCS, d) for d in (32, 128, 512, 2048)] + [(25, 32), (25, 128)]
    if not args.skip_large:
        sizes += [(ARCS, 8192), (args.large_curves, args.large_divisions)]
    size_table(sizes, args.superlu_up_to)
    comparison(ARCS, 32)
    if not args.skip_cases:
        case_table()


if __name__ == "__main__":
    main()
