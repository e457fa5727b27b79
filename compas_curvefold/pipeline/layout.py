"""A foldable crease layout from a target surface alone, as a model ready to fold.

:func:`generate_layout` traces a pleat layout on the surface
(:func:`compas_curvefold.geometry.layout.crease_layout`), refines it into
its exact pleat (:func:`compas_curvefold.exact.refine.refine_layout`; the
``auto`` family tries the asymptotic layout first and the pseudo-geodesic
one where the asymptotic one does not refine) and
returns the refined creases as a :class:`~compas_curvefold.pipeline.model.Model`;
:func:`compas_curvefold.io.rhino.write.write_model_3dm` writes it as a normal input .3dm (the surface on
layer ``surface``, the curves, sheet edges first and last, on ``creases``),
so ``curvefold run design.3dm`` folds it.
"""

from dataclasses import dataclass
from dataclasses import replace

from compas_curvefold.errors import InputError
from compas_curvefold.exact.refine import refine_layout
from compas_curvefold.exact.settings import ExactResult
from compas_curvefold.geometry.curves import CreaseCurve
from compas_curvefold.geometry.curves import prepare_creases
from compas_curvefold.geometry.layout import Layout
from compas_curvefold.geometry.layout import LayoutSettings
from compas_curvefold.geometry.layout import crease_layout
from compas_curvefold.pipeline.model import Model


@dataclass
class GeneratedLayout:
    """A generated layout.

    Attributes
    ----------
    model : Model
        The target surface and the refined curves (sheet edge, creases, sheet edge).
    traced : Layout
        The traced layout the refinement started from (its settings name
        the family traced: never ``auto``).
    solved : ExactResult
        The refinement's exact pleat.
    """

    model: Model
    traced: Layout
    solved: ExactResult


def generate_layout(surface, settings=None, divisions=32, units="Meters", name="layout", progress=None):
    """Trace and refine a foldable pleat layout on ``surface``.

    Parameters
    ----------
    surface : target surface
    settings : LayoutSettings, optional
    divisions : int
        Segments along every curve of the refinement.
    units : str
        Model units' name.
    name : str
        The model's name.
    progress : callable, optional
        ``progress(level, levels)`` during the refinement.

    Returns
    -------
    GeneratedLayout
        Its model's ``found`` lines say what was traced and whether it refined.

    Raises
    ------
    InputError
        Settings or a target no layout can use (``crease_layout``), or a
        refinement that did not converge and left creases that cross: no design
        to write.
    """
    settings = settings or LayoutSettings()
    first = "asymptotic" if settings.family == "auto" else settings.family
    traced = crease_layout(surface, replace(settings, family=first))
    refined = refine_layout(traced.curves, surface, divisions, progress=progress)
    found = [_traced(traced, units)]
    if settings.family == "auto" and not refined.solved.converged:
        found.append(f"the asymptotic layout did not refine into an exact pleat in {refined.solved.seconds:.1f} s")
        traced = crease_layout(surface, replace(settings, family="pseudo-geodesic"))
        refined = refine_layout(traced.curves, surface, divisions, progress=progress)
        found.append(_traced(traced, units))
    if refined.solved.converged:
        found.append(f"refined into an exact pleat in {refined.solved.seconds:.1f} s")
    else:
        found.append(f"the refinement did not converge in {refined.solved.seconds:.1f} s: the layout is no exact pleat")
        polylines = refined.solved.mesh.vertices[refined.solved.mesh.rows]
        try:  # the solve's own crease polylines: the written curves smooth them
            prepare_creases([CreaseCurve(p, closed=c.closed, name=c.name) for p, c in zip(polylines, refined.curves)])
        except InputError as error:
            raise InputError(
                f"the {traced.settings.family} layout did not refine into an exact pleat and its refined creases "
                f"are no design ({error}); give another number of creases, --family or --turn"
            ) from None
    return GeneratedLayout(Model(refined.curves, surface, units, name, found), traced, refined.solved)


def _traced(traced, units):
    """What was traced, for the model's ``found`` lines."""
    return f"{traced.settings.family} layout, {traced.settings.creases} creases, spacing {traced.spacing:.3g} {units}"
