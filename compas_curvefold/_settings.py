"""The base of the solvers' settings: JSON-ready copies and range checks that fail with one clear line."""

from dataclasses import asdict

import numpy as np

from compas_curvefold.errors import InputError


class Settings:
    """Mixin of the settings dataclasses (``DevelopSettings``, ``UnfoldSettings``, ``ExactSettings``)."""

    def as_dict(self):
        """JSON-ready settings."""
        return asdict(self)

    def require(self, names, low=0.0, strict=False):
        """Raise InputError unless every named setting is finite and ``>= low`` (``> low`` when ``strict``)."""
        for name in names:
            value = getattr(self, name)
            if not (np.isfinite(value) and (value > low if strict else value >= low)):
                raise InputError(f"{name} is {value}; give a finite value {'>' if strict else '>='} {low:g}")

    def require_count(self, name, least, what):
        """Raise InputError unless the named setting is a whole number of at least ``least`` (``what``: its unit)."""
        value = getattr(self, name)
        if int(value) < least:
            raise InputError(f"{name} is {value}; give at least {least} {what}".rstrip())
