"""Results stay what they were: every built-in case in both modes against stored coordinates and figures.

On the numpy the results were stored with, the coordinates must be bitwise identical; with
another numpy (other platforms, Python 3.9) they must agree to 1e-9 of the diagonal.
"""

import numpy as np
import pytest
from helpers.stored_results import compute
from helpers.stored_results import load

ARRAYS, META = load()
SAME_NUMPY = META["numpy"] == np.__version__


@pytest.mark.parametrize("name, mode", [key.split("/") for key in META["figures"]])
def test_results_are_the_stored_ones(name, mode):
    folded, flat, figures = compute(name, mode)
    stored_folded, stored_flat = ARRAYS[f"{name}/{mode}/folded"], ARRAYS[f"{name}/{mode}/flat"]
    diagonal = float(np.linalg.norm(np.ptp(stored_folded, axis=0)))
    if SAME_NUMPY:
        assert np.array_equal(folded, stored_folded) and np.array_equal(flat, stored_flat)
        assert figures == META["figures"][f"{name}/{mode}"]
    else:
        assert np.allclose(folded, stored_folded, rtol=0, atol=1e-9 * diagonal)
        assert np.allclose(flat, stored_flat, rtol=0, atol=1e-9 * diagonal)
