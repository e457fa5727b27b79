"""compas_curvefold: curved-crease folding on freeform surfaces.

Stages (each a plain function on arrays or small dataclasses):
target surface + crease curves -> strip mesh -> developable folded mesh ->
flat pattern -> report.  Units are the model units of the input (metres for
the built-in cases); relative tolerances are fractions of the bounding-box
diagonal unless a name says otherwise.

The public API is :data:`__all__`; its names are imported when first used, so
``import compas_curvefold`` stays cheap.  The layers below it, each importing
only from the ones before it: ``geometry``, ``mesh``, ``metrics``,
``kangaroo``, ``exact``, ``pipeline``, ``io``, ``grasshopper``, ``cli``.
"""

from compas_curvefold._lazy import lazy_names

__version__ = "0.1.0"

_PUBLIC = {
    "fold": "compas_curvefold.pipeline.fold",
    "FoldResult": "compas_curvefold.pipeline.fold",
    "Model": "compas_curvefold.pipeline.model",
    "model_from_3dm": "compas_curvefold.pipeline.model",
    "model_from_pattern": "compas_curvefold.pipeline.model",
    "built_in_case": "compas_curvefold.pipeline.cases",
    "write_outputs": "compas_curvefold.io.outputs",
    "read_fold": "compas_curvefold.io.fold",
    "validate_fold": "compas_curvefold.io.fold",
    "check_limits": "compas_curvefold.metrics.limits",
    "InputError": "compas_curvefold.errors",
    "DevelopSettings": "compas_curvefold.kangaroo.develop",
    "UnfoldSettings": "compas_curvefold.kangaroo.unfold",
    "ExactSettings": "compas_curvefold.exact.settings",
}

__all__ = sorted(_PUBLIC) + ["__version__"]


__getattr__, __dir__ = lazy_names(globals(), _PUBLIC, ())
