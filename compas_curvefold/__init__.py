"""compas_curvefold: curved-crease folding on freeform surfaces.

Stages (each a plain function on arrays or small dataclasses):
target surface + crease curves -> strip mesh -> developable folded mesh ->
flat pattern -> report.  Units are the model units of the input (metres for
the built-in cases); relative tolerances are fractions of the bounding-box
diagonal unless a name says otherwise.
"""

__version__ = "0.1.0"
