"""Fixtures shared by the test modules."""

import pytest
from helpers.refolding import install


@pytest.fixture(scope="session")
def rabbit_ear(tmp_path_factory):
    """A folder with rabbit-ear installed and a refold script (skips without node/npm)."""
    return install(tmp_path_factory.mktemp("rabbit_ear"))
