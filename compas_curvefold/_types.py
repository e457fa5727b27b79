"""Aliases used in signatures: numpy arrays by what they hold, and paths.

Numpy cannot spell an array's shape in a type, so each alias names it and the
docstrings give it: ``Points3`` is ``(n, 3)`` float in model units, ``Points2``
``(n, 2)`` float (a flat pattern), ``Faces`` ``(f, k)`` int (vertex indices,
counter-clockwise in the flat frame), ``Edges`` ``(e, 2)`` int, ``Values``
``(m,)`` float.
"""

import os
from typing import Union

import numpy as np
from numpy.typing import NDArray

Points3 = NDArray[np.float64]
"""``(n, 3)`` float: points in model units."""
Points2 = NDArray[np.float64]
"""``(n, 2)`` float: points of a flat pattern, model units."""
Faces = NDArray[np.int64]
"""``(f, k)`` int: faces as vertex indices, counter-clockwise in the flat frame."""
Edges = NDArray[np.int64]
"""``(e, 2)`` int: edges as vertex pairs."""
Values = NDArray[np.float64]
"""``(m,)`` float: one value per item."""
PathLike = Union[str, "os.PathLike[str]"]
"""A file or folder path."""
