"""Pytest fixtures of the background point-mass compilation (:mod:`runout.accuracy.warm`), shared by the
conftests of ``tests/accuracy`` and ``tests/effects``: ``from runout.accuracy.warm_fixtures import *``.

Only the test suites import this module (it needs pytest, a test dependency).
"""

import pytest

from runout.accuracy import warm

__all__ = ["_warm_pointmass_kernels", "pointmass_kernels"]


@pytest.fixture(scope="session", autouse=True)
def _warm_pointmass_kernels():
    """Start compiling the point-mass kernels at the beginning of the session; wait for it at the end."""
    warm.start()
    yield
    warm.wait()


@pytest.fixture
def pointmass_kernels():
    """Wait until the background compilation is done (point-mass tests request this first)."""
    warm.wait()
