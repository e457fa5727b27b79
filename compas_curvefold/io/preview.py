"""``preview.png``: the folded model, the flat pattern, the angle-sum deviation and the convergence history.

Four panels, after the paper's figures:

1. the folded model in 3D, faces coloured by the mean angle-sum deviation of
   their corners (Figure 8's yellow panel);
2. the flat pattern in mountain/valley colours (red/blue, boundary black,
   rulings pale yellow);
3. the angle-sum deviation as a colour map over the flat pattern (Figure 9);
4. the convergence history, every series of ``result.history`` (but the
   iteration counters and the bookkeeping of the exact solve: level, start,
   phase, damping, time) against the iteration on a log scale (Figure 3 as
   numbers), or a note when the result came from no iterative solve.

The angle-sum deviation of a vertex is ``|sum of folded corner angles - sum of
flat corner angles|`` in degrees: at an interior vertex the flat sum is 2 pi, so
it is the angle defect; at a boundary vertex it shows how far the fold changed
the boundary angle.  Drawn on matplotlib's Agg canvas directly (no pyplot,
no display, no change to the session's backend).
"""

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from compas_curvefold.metrics.measures import corner_angle_sums

COLOURMAP = "YlOrRd"


COUNTERS = ("iteration", "iterations")


# Bookkeeping series of a solve's history: which level, start or phase a step belongs to, and when.
BOOKKEEPING = ("divisions", "start", "phase", "seconds", "damping")


LINE_COLOURS = {"B": "#000000", "M": "#ff0000", "V": "#0000ff", "ruling": "#e6c800"}


def angle_sum_deviation(result):
    """Per-vertex ``|folded angle sum - flat angle sum|``, (n,) float, degrees."""
    folded = corner_angle_sums(result.folded, result.faces)
    flat = corner_angle_sums(result.flat, result.faces)
    return np.degrees(np.abs(folded - flat))


def write_preview_png(path, result, dpi=110):
    """Draw the four-panel preview of a result into a PNG.

    Parameters
    ----------
    path : str or os.PathLike
    result : FoldResult
    dpi : int
        Resolution of the 14 x 10 inch figure.
    """
    deviation = angle_sum_deviation(result)
    norm = Normalize(vmin=0.0, vmax=max(float(deviation.max()), 1e-12))
    figure = Figure(figsize=(14, 10))
    FigureCanvasAgg(figure)
    _folded_panel(figure.add_subplot(2, 2, 1, projection="3d"), result, deviation, norm)
    _pattern_panel(figure.add_subplot(2, 2, 2), result)
    _deviation_panel(figure, figure.add_subplot(2, 2, 3), result, deviation, norm)
    _history_panel(figure.add_subplot(2, 2, 4), result.history)
    figure.suptitle(_headline(result, deviation))
    figure.tight_layout()
    figure.savefig(str(path), dpi=dpi)


def _folded_panel(axes, result, deviation, norm):
    colours = matplotlib.colormaps[COLOURMAP](norm(deviation[result.faces].mean(axis=1)))
    polygons = Poly3DCollection(result.folded[result.faces], facecolors=colours, edgecolors=(0, 0, 0, 0.25), shade=True)
    polygons.set_linewidth(0.3)
    axes.add_collection3d(polygons)
    low, high = result.folded.min(axis=0), result.folded.max(axis=0)
    pad = np.maximum(0.01 * (high - low).max() - (high - low), 0.0) / 2  # a flat model: no zero-height axis
    low, high = low - pad, high + pad
    axes.set_xlim(low[0], high[0])
    axes.set_ylim(low[1], high[1])
    axes.set_zlim(low[2], high[2])
    axes.set_box_aspect(np.maximum(high - low, 0.02 * (high - low).max()))
    axes.locator_params(nbins=4)
    axes.set_title("Folded model, faces by angle-sum deviation")
    axes.set_xlabel(f"x [{result.units}]")
    axes.set_ylabel("y")
    axes.set_zlabel("z")


def _pattern_panel(axes, result):
    kind = np.asarray(result.edge_kind)
    segments = result.flat[result.edges]
    layers = [
        ("rulings", kind == "ruling", LINE_COLOURS["ruling"], 0.5),
        ("mountain", (kind == "crease") & (result.assignment == "M"), LINE_COLOURS["M"], 1.4),
        ("valley", (kind == "crease") & (result.assignment == "V"), LINE_COLOURS["V"], 1.4),
        ("boundary", kind == "boundary", LINE_COLOURS["B"], 1.2),
    ]
    for label, mask, colour, width in layers:
        axes.add_collection(LineCollection(segments[mask], colors=colour, linewidths=width, label=label))
    _flat_axes(axes, result, "Flat pattern (mountain red, valley blue)")
    axes.legend(loc="upper right", fontsize="small")


def _deviation_panel(figure, axes, result, deviation, norm):
    triangles = np.concatenate([result.faces[:, [0, 1, 2]], result.faces[:, [0, 2, 3]]])
    image = axes.tripcolor(
        result.flat[:, 0], result.flat[:, 1], triangles, deviation, shading="gouraud", cmap=COLOURMAP, norm=norm
    )
    _flat_axes(axes, result, "Angle-sum deviation on the flat pattern")
    figure.colorbar(image, ax=axes, label="|folded - flat angle sum| [deg]")


def _stage_offsets(history):
    """Iteration numbers of every series, each stage (``<stage>:...``) following the one before."""
    offsets, start = {}, 0
    for name in history:
        stage = name.split(":", 1)[0] if ":" in name else ""
        if stage not in offsets:
            offsets[stage] = start
            iterations = history.get(f"{stage}:iteration" if stage else "iteration") or []
            start += int(iterations[-1]) if len(iterations) else 0
    return offsets


def _history_panel(axes, history):
    series = {
        name: np.asarray(values, dtype=float)
        for name, values in history.items()
        if len(values) and not name.endswith(COUNTERS) and name.rsplit(":", 1)[-1] not in BOOKKEEPING
    }
    series = {name: values for name, values in series.items() if np.any(values > 0)}
    axes.set_title("Convergence history")
    if not series:
        axes.text(0.5, 0.5, "no iterative solve recorded", ha="center", va="center", transform=axes.transAxes)
        axes.set_axis_off()
        return
    offsets = _stage_offsets(history)
    for name, values in series.items():
        stage = name.split(":", 1)[0] if ":" in name else ""
        counter = np.asarray(history.get(f"{stage}:iteration" if stage else "iteration") or [], dtype=float)
        x = counter + offsets[stage] if len(counter) == len(values) else np.arange(1, len(values) + 1)
        axes.plot(x, np.where(values > 0, values, np.nan), label=name, linewidth=1)
    axes.set_yscale("log")
    axes.set_xlabel("iteration (generation, then unfolding)" if "develop" in offsets else "iteration")
    axes.set_ylabel("value (model units; rad for angles)")
    axes.grid(True, which="both", alpha=0.3)
    axes.legend(fontsize="x-small", ncol=2 if len(series) > 6 else 1)


def _flat_axes(axes, result, title):
    low, high = result.flat.min(axis=0), result.flat.max(axis=0)
    pad = 0.03 * (high - low).max()
    axes.set_xlim(low[0] - pad, high[0] + pad)
    axes.set_ylim(low[1] - pad, high[1] + pad)
    axes.set_aspect("equal")
    axes.set_title(title)
    axes.set_xlabel(f"x [{result.units}]")
    axes.set_ylabel("y")


def _headline(result, deviation):
    mode = result.report.get("mode", "result")
    return (
        f"{mode}: {len(result.folded)} vertices, {len(result.faces)} faces; "
        f"max angle-sum deviation {deviation.max():.3g} deg"
    )
