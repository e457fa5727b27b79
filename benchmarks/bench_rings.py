"""Closed creases (rings around a hole) in exact mode: what they ask of the sheet, and where the solve stops.

Run ``python benchmarks/bench_rings.py [--divisions 32] [--write]`` (``--write``
rewrites the README's table between its ``rings-table`` markers).  Per design it
prints

* its curvedness (max distance of the design curves from their best-fit plane /
  their bounding-box diagonal);
* how far its rings are from the target's asymptotic curves: the median over
  the interior rings of median |k_n| / kappa along them
  (``geometry.foldability.check_design``; 0 for an asymptotic curve, 1 for a
  normal section).  A pleat of narrow strips that follows a surface has its
  creases along the surface's asymptotic curves (README, "Foldable layouts");
  on a saddle no closed curve is one, but on ``z = h r^4 cos 2 theta`` every
  circle about the centre is (the second derivative of ``r^4 cos 2 theta``
  along a circle, ``f_r / r + f_thetatheta / r^2``, vanishes);
* the turning the annulus must shed: the developed outer ring of the untouched
  mesh turns by 2 pi plus the Gauss-Bonnet content of the target inside it
  (the holonomy row of ``exact.constraints.Constraints``, radians), which the
  fold must take up;
* the exact fold (``pipeline.fold``): least median |fold| of a ring, fidelity
  and surface gains, the shortest ruling over its untouched length (a
  collapsed quad: near 0), planarity and the exact limits it misses.

The designs: the strong hypar's circular pleat (``hypar-pleat-rings``), closed
rings on the skewed freeform saddle (``saddle-rings`` of
``pipeline.designs``), and rings around a hole on the surface whose circles are
asymptotic, a degree-4 Bezier patch ``z = h (a^4 - b^4) = h r^4 cos 2 theta``
(a, b = 2x / size, 2y / size) at two heights.
"""

import argparse
from math import comb

import numpy as np
from tables import README
from tables import rewrite
from tables import table

from compas_curvefold.exact.constraints import Constraints
from compas_curvefold.geometry import pattern as patterns
from compas_curvefold.geometry.foldability import check_design
from compas_curvefold.geometry.foldability import curvedness
from compas_curvefold.geometry.nurbs import NurbsSurfaceData
from compas_curvefold.geometry.surfaces import NurbsTargetSurface
from compas_curvefold.mesh.strip import strip_mesh
from compas_curvefold.pipeline.cases import case_model
from compas_curvefold.pipeline.designs import design_model
from compas_curvefold.pipeline.fold import fold
from compas_curvefold.pipeline.model import model_from_pattern


def bernstein(values, degree):
    """Bernstein coefficients (degree + 1,) of the polynomial sampled by ``values(u)`` on [0, 1]."""
    u = np.linspace(0.0, 1.0, degree + 1)
    basis = np.array([[comb(degree, i) * t**i * (1 - t) ** (degree - i) for i in range(degree + 1)] for t in u])
    return np.linalg.solve(basis, values(u))


def asymptotic_circles(size=1.0, height=0.15):
    """The exact degree 4 x 4 Bezier patch z = height (a^4 - b^4) over a square plan ``size`` across."""
    line = bernstein(lambda u: 2.0 * u - 1.0, 4)
    quartic = bernstein(lambda u: (2.0 * u - 1.0) ** 4, 4)
    one = np.ones(5)
    points = np.stack(
        [
            0.5 * size * line[:, None] * one[None, :],
            0.5 * size * one[:, None] * line[None, :],
            height * (quartic[:, None] * one[None, :] - one[:, None] * quartic[None, :]),
        ],
        axis=-1,
    )
    knots = np.array([0.0] * 4 + [1.0] * 4)
    data = NurbsSurfaceData(4, 4, points, np.ones((5, 5)), knots, knots.copy())
    return NurbsTargetSurface(data, name=f"z = {height} r^4 cos 2t")


def designs():
    """(name, model) of the ring designs."""
    rings = patterns.concentric_rings(count=6, hole=0.3)
    return [
        ("hypar-pleat-rings (strong hypar)", case_model("hypar-pleat-rings")),
        ("saddle-rings (skewed saddle)", design_model("saddle-rings")),
        *[
            (f"asymptotic circles, h = {h}", model_from_pattern(asymptotic_circles(1.0, h), rings, name="rings"))
            for h in (0.15, 0.3)
        ],
    ]


def asymptotic_share(model):
    """Median over the interior rings of the median |k_n| / kappa along them (0: asymptotic curves)."""
    report = check_design(model.curves, model.surface)
    return float(np.median([np.median(np.abs(c.kappa_n) / np.maximum(c.kappa, 1e-300)) for c in report.creases]))


def turning(model, divisions):
    """Turning of the untouched annulus's developed outer ring, less 2 pi (radians): what the fold must shed."""
    mesh = strip_mesh(model.curves, divisions)
    return float(Constraints(mesh, mesh.vertices)(mesh.vertices, jacobian=False)[-3])


HEADER = (
    "rings on",
    "off its plane",
    "|k_n| / kappa",
    "turning to shed (rad)",
    "least median fold",
    "fidelity gain",
    "surface gain",
    "shortest ruling / untouched",
    "planarity",
    "limits failed",
)


def row(name, model, divisions):
    report = fold(model, divisions=divisions, mode="exact").report
    return [
        name,
        f"{curvedness(model.curves):.1%}",
        f"{asymptotic_share(model):.2f}",
        f"{turning(model, divisions):+.3f}",
        f"{report['crease_fold_median_min']:.1f}°",
        f"{report['fidelity_gain_rms']:.2f}",
        f"{report['surface_gain_rms']:.2f}",
        f"{report['ruling_min_ratio']:.3f}",
        f"{report['planarity_max']:.1e}",
        ", ".join(report["limits_failed"]) or "none",
    ]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--divisions", type=int, default=32)
    parser.add_argument("--write", action="store_true", help="rewrite the README's rings table")
    args = parser.parse_args()
    lines = table(HEADER, [row(name, model, args.divisions) for name, model in designs()])
    print("\n".join(lines))
    if args.write and rewrite(README, "rings-table", lines):
        print(f"rewrote {README.name}")


if __name__ == "__main__":
    main()
