"""Compile the point-mass kernel for ``tests/accuracy`` and ``tests/effects`` in a background process.

The point-mass model has one compiled kernel for every effect set and terrain (about 26 s of CPU from a
cold numba cache). Their conftests import the fixtures below (``from pointmass_warm import *``): the
session fixture starts this file as a separate process at the beginning of the session, which compiles
the kernel into the on-disk cache on the second core while the tests of the other models run, and the
point-mass tests request ``pointmass_kernels`` first, which waits for it, so that the two processes
never write the same cache index at once. The results do not depend on it: without the process the
kernel compiles in the test that first needs it. ``RUNOUT_NO_WARM=1`` switches it off.

``python tests/pointmass_warm.py`` compiles it by running tiny versions of the scenes.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from runout.accuracy import pointmass as A
from runout.pointmass.simulation import run_path

ROOT = Path(__file__).resolve().parents[1]
_PROCESS: subprocess.Popen | None = None

__all__ = ["_warm_pointmass_kernels", "pointmass_kernels"]


def compile_all() -> None:
    """Run tiny scenes through the kernel: an analytic plane, the analytic bowl and its DEM."""
    run_path(A.pointmass_scene(A.plane(30.0), A.closed_form_effects(mu=0.2, c=1e-3), A.START, {"t_max_s": 1.0}))
    run_path(A.pointmass_scene({**A.BOWL, "spacing_m": 40.0}, A.DEM_EFFECTS, A.BOWL_START, {"t_max_s": 1.0}))
    with tempfile.TemporaryDirectory() as tmp:
        dem = A.write_bowl_dem(Path(tmp), 40.0)
        run_path(A.pointmass_scene({"kind": "dem", "path": str(dem)}, A.DEM_EFFECTS, A.BOWL_START, {"t_max_s": 1.0}))


def start() -> None:
    """Start the background compilation once per process (no-op if already started or disabled)."""
    global _PROCESS
    if _PROCESS is not None or os.environ.get("RUNOUT_NO_WARM"):
        return
    env = {**os.environ, "RUNOUT_NO_WARM": "1",
           "PYTHONPATH": os.pathsep.join(filter(None, (str(ROOT), os.environ.get("PYTHONPATH"))))}
    _PROCESS = subprocess.Popen([sys.executable, str(Path(__file__))], stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL, env=env, cwd=ROOT)


def wait() -> None:
    """Wait for the background compilation (if one was started); its failure only costs time."""
    if _PROCESS is not None:
        _PROCESS.wait()


@pytest.fixture(scope="session", autouse=True)
def _warm_pointmass_kernels():
    """Start compiling the point-mass kernels at the beginning of the session; wait for it at the end."""
    start()
    yield
    wait()


@pytest.fixture
def pointmass_kernels():
    """Wait until the background compilation is done (point-mass tests request this first)."""
    wait()


if __name__ == "__main__":  # run as a process by start()
    compile_all()
