"""The ``curvefold`` command."""
