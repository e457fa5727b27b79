"""Time the Kangaroo mirror: vectorised goals against a per-particle loop, and the stages against divisions.

The baseline is the same update rule written particle by particle and goal by
goal in plain Python (the way kangaroo-py and a naive port of K2Goals run),
measured in the same run on the same mesh, so the figure that matters is the
ratio, not the seconds.

    python benchmarks/bench_kangaroo.py [--iterations 200]
"""

import argparse
import resource
import time

import numpy as np

from compas_curvefold.geometry.curves import prepare_creases
from compas_curvefold.kangaroo.develop import DevelopSettings
from compas_curvefold.kangaroo.develop import develop
from compas_curvefold.kangaroo.develop import generation_goals
from compas_curvefold.kangaroo.solver import KangarooSolver
from compas_curvefold.kangaroo.unfold import unfold
from compas_curvefold.mesh.strip import strip_mesh
from compas_curvefold.pipeline.cases import case_model


def loop_step(x, v, goals, damping=0.9):
    """One Kangaroo iteration, particle by particle (the baseline)."""
    n = len(x)
    x += v
    force = [np.zeros(3) for _ in range(n)]
    weight = [0.0] * n
    for g in goals:
        moves, weights = g.moves(x)
        for row, particles in enumerate(g.indices.tolist()):
            for j, p in enumerate(particles):
                force[p] = force[p] + weights[row, j] * moves[row, j]
                weight[p] += weights[row, j]
    for p in range(n):
        if not force[p].any():
            v[p] = 0.0
            continue
        a = force[p] / weight[p]
        x[p] += a
        v[p] += a
        if a @ v[p] < 0:
            v[p] *= damping


def time_steps(iterations, divisions):
    curves = prepare_creases(case_model("hypar-waves").curves)
    mesh = strip_mesh(curves, divisions)
    settings = DevelopSettings().resolved(divisions)
    goals = generation_goals(mesh, curves, settings)
    solver = KangarooSolver(mesh.vertices, goals)
    t0 = time.perf_counter()
    for _ in range(iterations):
        solver.step()
    vectorised = (time.perf_counter() - t0) / iterations
    x, v = mesh.vertices.copy(), np.zeros_like(mesh.vertices)
    goals = generation_goals(mesh, curves, settings)
    t0 = time.perf_counter()
    for _ in range(iterations):
        loop_step(x, v, goals)
    looped = (time.perf_counter() - t0) / iterations
    same = float(np.abs(x - solver.x).max())
    return len(mesh.vertices), vectorised, looped, same


def time_stages(divisions):
    curves = prepare_creases(case_model("hypar-waves").curves)
    mesh = strip_mesh(curves, divisions)
    t0 = time.perf_counter()
    developed = develop(mesh, curves)
    t1 = time.perf_counter()
    flat = unfold(developed.mesh)
    t2 = time.perf_counter()
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    return len(mesh.vertices), t1 - t0, t2 - t1, flat.iterations, peak


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--iterations", type=int, default=200)
    args = parser.parse_args()
    print("one solver iteration, vectorised vs per-particle loop (same goals, same mesh)")
    print("| divisions | vertices | vectorised (ms) | loop (ms) | speed-up | max difference |")
    print("|---|---|---|---|---|---|")
    for divisions in (16, 32, 64):
        n, vec, loop, same = time_steps(args.iterations, divisions)
        print(f"| {divisions} | {n} | {vec * 1e3:.3f} | {loop * 1e3:.2f} | {loop / vec:.0f}x | {same:.1e} |")
    print()
    print("whole stages at the default settings (peak resident memory of the process so far)")
    print("| divisions | vertices | develop (s) | unfold (s) | unfold iterations | peak RSS (MB) |")
    print("|---|---|---|---|---|---|")
    for divisions in (16, 32, 64):
        n, dev, unf, its, peak = time_stages(divisions)
        print(f"| {divisions} | {n} | {dev:.2f} | {unf:.2f} | {its} | {peak / 1e6:.1f} |")


if __name__ == "__main__":
    main()
