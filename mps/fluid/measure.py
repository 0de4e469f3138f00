"""Measurements on a running MPS simulation that need no scene."""

from __future__ import annotations

import numpy as np


def tracer_displacements(sim) -> dict:
    """Glide-study displacements of the marked column (marker 1): top and bottom particles.

    ``U_a``: slope-parallel displacement of the top tracer, ``U_g``: of the bottom tracer, ``V_a``:
    settlement (slope-normal displacement downwards, positive) of the top tracer (m).
    """
    p, nf = sim.particles, sim.n_fluid
    m = p.marker[:nf] == 1
    if not np.any(m):
        return {}
    x, x0 = p.x[:nf][m], p.x0[:nf][m]
    top, bottom = int(np.argmax(x0[:, -1])), int(np.argmin(x0[:, -1]))
    return {"U_a_m": float(x[top, 0] - x0[top, 0]), "U_g_m": float(x[bottom, 0] - x0[bottom, 0]),
            "V_a_m": float(x0[top, -1] - x[top, -1]), "tracer_particles": int(m.sum())}
