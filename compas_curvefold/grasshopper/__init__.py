"""The Grasshopper edge: the stable surface ``gh_components`` import, and the Hops server.

Components import only from here (``from compas_curvefold.grasshopper import
...``), so the package can be reorganised without breaking components a user
has installed.  Names are imported when first used: a component pays only for
what it touches.
"""

import importlib

_PUBLIC = {
    "exchange": "compas_curvefold.grasshopper.exchange",
    "InputError": "compas_curvefold.errors",
    "HyparSurface": "compas_curvefold.geometry.surfaces",
    "crease_pattern": "compas_curvefold.geometry.pattern",
    "flow_along_surface": "compas_curvefold.geometry.pattern",
    "corner_angle_sums": "compas_curvefold.metrics.measures",
    "check_limits": "compas_curvefold.metrics.limits",
    "DevelopSettings": "compas_curvefold.kangaroo.develop",
    "UnfoldSettings": "compas_curvefold.kangaroo.unfold",
    "ExactSettings": "compas_curvefold.exact.settings",
    "default_writers": "compas_curvefold.io.outputs",
    "write_outputs": "compas_curvefold.io.outputs",
    "angle_sum_deviation": "compas_curvefold.io.preview",
}

__all__ = sorted(_PUBLIC)


def __getattr__(name):
    """Import a name of the stable surface on first use (PEP 562)."""
    module = _PUBLIC.get(name)
    if module is None:
        raise AttributeError(f"module 'compas_curvefold.grasshopper' has no attribute {name!r}")
    module = importlib.import_module(module)
    value = module if name == "exchange" else getattr(module, name)
    globals()[name] = value
    return value
